// The arm-controller's core: what the node does with each message it receives, without the bus.
// It maps a state to a command (LawSwitch: hot-swap, torque-jump bound), a LYAPUNOV report
// (LyapunovReporter) and, at its period or on a lifecycle change, a status; it applies
// selections, references (ReferenceInForce), objectives, payloads and timed requests
// (SelectionSchedule), runs the certificate guard and the stall detector, and refuses bad
// input. Its outputs go, in publication order, to a ControllerPublisher: the node's encodes and
// publishes them, a test's or armlog replay-controller's keeps them.
//
// Inputs are decoded messages (the node checks the counts and decodes), except references and
// objectives, whose pure input classes take the bytes (reference_input.hpp, objective_input.hpp).
// In realtime a reference larger than async_reference_bytes is decoded on the core's reference
// thread (reference_decoder.hpp) and applied at the next state or poll(). Not thread-safe: one
// thread calls every method.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/certificate_guard.hpp"
#include "arm/controller/law_switch.hpp"
#include "arm/controller/stall_detector.hpp"
#include "arm/messages/live_sequence.hpp"
#include "arm/messages/sender_seq_memory.hpp"
#include "arm/model/loaders.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/parameter_estimate_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "controller_options.hpp"
#include "controller_wire.hpp"
#include "lyapunov_reporter.hpp"
#include "reference_in_force.hpp"
#include "reference_input.hpp"
#include "selection_schedule.hpp"

namespace arm_msgs {
class arm_state_t;
class controller_select_t;
class plant_payload_t;
}  // namespace arm_msgs

namespace arm::controller {

class ObjectiveInput;
class ReferenceDecoder;

/// Where the core's outputs go, one call per message, in the order they are to be published.
class ControllerPublisher {
 public:
  virtual ~ControllerPublisher() = default;
  virtual void command(const arm_msgs::arm_command_t& m) = 0;
  /// The newest command() again, unchanged (a lockstep re-send of the state it answered).
  virtual void command_again() = 0;
  virtual void status(const arm_msgs::controller_status_t& m) = 0;
  virtual void lyapunov(const arm_msgs::lyapunov_report_t& m) = 0;
  virtual void refusal(const arm_msgs::refusal_t& m) = 0;
  /// A stall event; the same message again (same seq) while the arm stays at the stall.
  virtual void stall(const arm_msgs::stall_event_t& m) = 0;
  virtual void estimate(const arm_msgs::parameter_estimate_t& m) = 0;
};

/// The clocks the core reads. Defaults: the process's steady clock and the system clock.
struct ControllerClocks {
  std::function<double()> steady;       ///< [s] monotonic (timeouts, compute time)
  std::function<std::int64_t()> utime;  ///< [us] since 1970 (realtime stamps)
};

/// The channels of a prefix (the node subscribes and publishes on them; the core signs commands
/// for `command` and names channels in its log lines).
struct ControllerChannels {
  ControllerChannels() = default;
  explicit ControllerChannels(const std::string& prefix);
  std::string state, command, select, reference, status, lyapunov, refusal, objective, stall,
      payload, estimate;
};

class ControllerCore {
 public:
  /// Throws std::invalid_argument for bad options (message says what to change) or if the
  /// initial law or a scheduled event is refused (naming it). `out` must outlive the core.
  ControllerCore(const model::RobotDescription& robot, const ControllerNodeOptions& options,
                 ControllerPublisher& out, ControllerClocks clocks = {});
  ~ControllerCore();
  ControllerCore(const ControllerCore&) = delete;
  ControllerCore& operator=(const ControllerCore&) = delete;

  /// A decoded ARM_STATE received at steady time `received` [s]: one command (or a refusal, or
  /// for a lockstep re-send the cached command), a LYAPUNOV report on armed cycles, a status
  /// when due. The node has checked the counts against the packet.
  void on_state(const arm_msgs::arm_state_t& s, const std::string& channel, double received);
  /// A decoded CONTROLLER_SELECT: authenticated, checked, applied now or scheduled.
  void on_select(const arm_msgs::controller_select_t& m, const std::string& channel);
  /// An encoded ARM_REFERENCE (counts, re-send, decode and checks are the core's).
  void on_reference(const std::string& channel, const void* data, int size);
  /// An encoded ARM_OBJECTIVE (ObjectiveInput's checks and version rule).
  void on_objective(const std::string& channel, const void* data, int size);
  /// A decoded PLANT_PAYLOAD: the truth and the robot model the certificates are judged on.
  void on_payload(const arm_msgs::plant_payload_t& m, const std::string& channel);
  /// A message the node could not decode: counted and published as a refusal.
  void refuse(const std::string& channel, const char* type, std::int64_t sender, std::int64_t seq,
              int reason, const std::string& field, const std::string& text);
  /// Realtime bookkeeping without blocking: finished references, the state timeout and the
  /// periodic status (on steady time). Lockstep: nothing.
  void poll();

  [[nodiscard]] const LawSwitch& law_switch() const { return *switch_; }
  [[nodiscard]] const ControllerNodeCounters& counters() const { return counters_; }
  [[nodiscard]] const ControllerNodeOptions& options() const { return options_; }
  [[nodiscard]] const ControllerChannels& channels() const { return channels_; }
  [[nodiscard]] const model::RobotDescription& robot() const { return robot_; }
  [[nodiscard]] std::int64_t session() const { return session_; }
  [[nodiscard]] bool stale() const { return stale_; }
  [[nodiscard]] const std::optional<CertificateGuard>& guard() const { return guard_; }
  /// [s] steady time since construction.
  [[nodiscard]] double wall() const;

 private:
  void validate_options();
  void schedule_initial(const ControlContext& context);
  void apply_reference(const std::string& channel, ReferenceResult result, bool superseded);
  void collect_references();
  void apply_due(std::int64_t utime, std::int64_t sim_utime);
  void handle_select(std::int64_t sender, std::int64_t request_id, int action,
                     const std::string& law, const ParameterValues& values);
  void hold_set_point(const Eigen::VectorXd& q);
  Reference reference_at(std::int64_t utime);
  void publish_command(bool armed, const Eigen::VectorXd& tau);
  void publish_lyapunov(const Reference& reference, bool discontinuous);
  void guard_report(const arm_msgs::lyapunov_report_t& report);
  void publish_status();
  void publish_estimate();
  void check_stall();
  [[nodiscard]] std::int64_t stamp() const;

  ControllerNodeOptions options_;
  model::RobotDescription robot_;
  ControllerPublisher& out_;
  ControllerClocks clocks_;
  ControllerChannels channels_;
  std::unique_ptr<LawSwitch> switch_;
  std::vector<std::string> joint_names_;       // the robot's, in order (a reference must name them)
  std::unique_ptr<ReferenceDecoder> decoder_;  // realtime with async_reference_bytes > 0
  // the newest reference on the decoding thread: its re-sends are skipped
  std::optional<wire::ReferenceKey> pending_key_;
  model::Model truth_;  // the robot file's model + the plant's announced payload
  Eigen::Vector3d payload_com_ = Eigen::Vector3d::Zero();
  double payload_mass_ = 0.0;
  std::int64_t payload_sender_ = 0, payload_seq_ = -1;  // newest plant_payload_t taken
  ControllerNodeCounters counters_;
  JointState state_;  // newest state processed
  ReferenceInForce reference_;
  SelectionSchedule schedule_;
  /// The newest selection seq from each sender (the last 64 senders; the least recently
  /// heard forgotten first), so that a duplicated or replayed selection is refused, never
  /// re-applied.
  static constexpr std::size_t kMaxSelectSenders = 64;
  messages::SenderSeqMemory select_seqs_{kMaxSelectSenders};
  // the messages as last filled (the status reads the newest report; a stall is re-sent as is)
  arm_msgs::arm_command_t command_msg_{};
  arm_msgs::controller_status_t status_msg_;
  arm_msgs::lyapunov_report_t lyapunov_msg_;
  arm_msgs::refusal_t refusal_msg_;
  arm_msgs::stall_event_t stall_msg_;
  arm_msgs::parameter_estimate_t estimate_msg_;

  std::int64_t session_ = 0;
  std::int64_t plant_session_ = 0;  // sender of the newest state
  std::int64_t plant_nonce_ = 0;    // its session_nonce (the plant start), echoed in commands
  std::int64_t state_seq_ = -1;     // newest state processed
  messages::LiveSequence state_stream_{messages::LiveSequenceOptions{}};  // which states to take
  std::int64_t state_utime_ = 0;
  // [us] the state's arm_state_t.sim_utime: time since the plant started in both clock modes,
  // the time of certificate reasons and log lines (utime is wall time in realtime).
  std::int64_t state_sim_utime_ = 0;
  std::int64_t command_seq_ = -1, status_seq_ = -1, lyapunov_seq_ = -1, refusal_seq_ = -1,
               stall_seq_ = -1, estimate_seq_ = -1;
  std::int64_t last_status_utime_ = 0;
  double last_stall_send_time_ = 0.0;  // [s] state time the stall event last went out
  std::int64_t last_request_id_ = 0, last_request_sender_ = 0;
  double start_wall_ = 0.0;
  double last_state_wall_ = 0.0;
  double last_status_wall_ = 0.0;
  double cycle_time_sum_ = 0.0, cycle_time_max_ = 0.0;
  std::int64_t cycle_time_count_ = 0;
  std::vector<std::int32_t> joint_flags_;
  LyapunovReporter reporter_;
  std::optional<CertificateGuard> guard_;
  Eigen::VectorXd guard_hold_;         // [rad] q at the trip (empty until then)
  std::int64_t guard_trip_utime_ = 0;  // [us] state time of the trip
  std::int64_t guard_swaps_ = 0;       // switch_->num_swaps() at the last report (or the trip)
  bool guard_settled_ = false;  // a law was swapped in after the trip (the guard's, or selected)
  std::unique_ptr<ObjectiveInput> objectives_;
  StallDetector stall_;
  int last_request_result_ = 0;
  int state_flags_ = 0;
  bool have_state_ = false;
  bool stale_ = false;
  bool faulted_ = false;
  bool lyapunov_break_ = false;
  bool objective_changed_ = false;  // V is not differenced across a change of objective
  bool robot_changed_ = false;      // ... nor across a payload the plant announced
};

}  // namespace arm::controller
