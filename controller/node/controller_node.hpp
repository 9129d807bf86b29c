// The arm-controller node: subscribes to <prefix>/ARM_STATE, <prefix>/CONTROLLER_SELECT and
// <prefix>/ARM_REFERENCE on an lcm::LCM it is given, runs the active law through a LawSwitch
// (hot-swap, torque-jump bound) and publishes <prefix>/ARM_COMMAND (one per state),
// <prefix>/CONTROLLER_STATUS, <prefix>/LYAPUNOV and <prefix>/REFUSAL. All the work happens in
// the LCM handlers, so a test can put it on the same memq:// instance as a PlantNode and let the
// plant's run() dispatch both; main() calls run() (which also watches the state timeout). The
// one exception: in realtime, a reference larger than async_reference_bytes is decoded on the
// node's reference thread (reference_decoder.hpp) and applied at the next state or poll().
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/certificate.hpp"
#include "arm/controller/certificate_guard.hpp"
#include "arm/controller/control_law.hpp"
#include "arm/controller/law_switch.hpp"
#include "arm/controller/lyapunov_monitor.hpp"
#include "arm/controller/stall_detector.hpp"
#include "arm/messages/live_sequence.hpp"
#include "arm/messages/message_auth.hpp"
#include "arm/messages/sender_seq_memory.hpp"
#include "arm/model/loaders.hpp"
#include "arm/planner/objective.hpp"
#include "controller_wire.hpp"
#include "parameter_estimate_wire.hpp"
#include "reference_input.hpp"

namespace arm_msgs {
class lyapunov_report_t;
}  // namespace arm_msgs

namespace lcm {
class LCM;
struct ReceiveBuffer;
class Subscription;
}  // namespace lcm

namespace arm::controller {

enum class ControllerClock { kLockstep, kRealtime };

class ObjectiveInput;
class ReferenceDecoder;

/// A timed event of a scenario for the controller, applied at the first state whose time is at
/// or after `at` (state time: sim time in lockstep, so the effect is on a defined cycle and the
/// run repeats bit for bit). kSelect swaps to `law` with `parameters` under the usual swap rules
/// (a refusal is reported in the status like any other); kSetPoint replaces the reference by a
/// fixed joint set point `set_point` (this drops any received trajectory); kObjective replaces the
/// task objective the task-encoding laws follow (as one received on ARM_OBJECTIVE would).
struct ScheduledEvent {
  enum class Kind { kSelect, kSetPoint, kObjective };
  Kind kind = Kind::kSelect;
  /// [s] sim time since the plant started (arm_state_t.sim_utime), in both clock modes: a
  /// scenario's script is in scenario time, which a realtime state's utime (wall time) is not
  double at = 0.0;
  std::string law;
  ParameterValues parameters;
  std::vector<double> set_point;                        ///< [rad], one per joint
  std::shared_ptr<const planner::Objective> objective;  ///< kObjective (validated by the node)
  std::string origin;  ///< where it came from, for messages ("scenario.yaml: events[2]")
};

struct ControllerNodeOptions {
  std::string prefix;  ///< channel prefix; "" = the robot's name
  ControllerClock clock = ControllerClock::kRealtime;
  std::string law;             ///< initial law ("" = none: answer with armed = false)
  ParameterValues parameters;  ///< its parameters
  double state_timeout = 0.1;  ///< [s] wall time without a state before commanding stops (realtime)
  /// [-] a state seq more than this above the newest of a live plant session waits for a
  /// follow-up before it is taken (messages::LiveSequence, rule 4); >= 1
  std::int64_t max_state_jump = 1000;
  double max_torque_jump = 10.0;   ///< [N m] per joint, on a swap
  double status_period = 0.1;      ///< [s] status every this much state time (lockstep: sim time)
  int lyapunov_every = 1;          ///< publish LYAPUNOV on every this many-th cycle (>= 1)
  double envelope_domain = 1.0;    ///< [rad, rad/s] radius of the domain a law's envelope needs
  double disturbance_bound = 0.0;  ///< [rad/s^2] |d| assumed by sec. 2.2.2's envelope
  double dt = 1e-3;                ///< [s] the control period laws are told
  std::vector<double> set_point;   ///< [rad] reference when none was received; empty = first q
  std::vector<ScheduledEvent> schedule;  ///< timed events (any order; applied in time order)
  StallOptions stall;  ///< when a task-encoding law's rest is a stall (sec. 4.2.2)
  /// the certificate check's tolerances and floors (--lyapunov-floor, the scenario's
  /// controller.lyapunov_floor)
  LyapunovMonitorOptions lyapunov_monitor;
  /// when a set-point law's arm is at rest away from its set point (CERT_VIOLATED): the
  /// thresholds and why the defaults are right are in certificate.hpp (--rest-speed,
  /// --rest-dwell, --rest-tolerance)
  RestDetectorOptions rest;
  /// [s] state time between re-sends of a stall event (same seq) while the arm stays at the
  /// stall, so that a receiver that lost the datagram still gets it; 0 = send once
  double stall_resend_period = 1.0;
  /// the controller's model is the robot file's with this error (controller_belief); the truth
  /// on PARAMETER_ESTIMATE stays the robot file's plus the plant's announced payload
  ModelError model_error;
  /// The certificate guard (off when empty; --guard, the scenario's controller.guard): when the
  /// active law's LYAPUNOV reports trip it (certificate_guard.hpp), the node holds the arm at the
  /// state's q with the guard law, swapped in through the LawSwitch, and says why in its status.
  std::optional<CertificateGuardOptions> guard;
  /// Authentication (off when empty): commands are signed with this key, and selections must
  /// carry its tag (arm/messages/message_auth.hpp); unsigned or forged selections are refused
  /// with REASON_UNAUTHENTICATED.
  std::optional<messages::AuthKey> auth_key;
  std::int64_t sender_id = 0;  ///< session id; 0 = random (62 bits)
  bool log = true;             ///< print refusals and state-timeout lines on stderr
  /// LCM's receive queue for ARM_STATE [messages] (LCM's own default is 30, 30 ms at 1 kHz:
  /// a node descheduled that long lost states silently; 1000 is 1 s)
  int state_queue_capacity = 1000;
  /// [bytes] realtime only: an ARM_REFERENCE larger than this is decoded and checked on the
  /// node's reference-decoding thread (reference_decoder.hpp) and takes effect at the first
  /// state after it is ready, so that the command stream does not pause for it; 0 = always in
  /// the handler. Lockstep always decodes in the handler (a run repeats bit for bit).
  std::size_t async_reference_bytes = 65536;
  /// For tests: run on the decoding thread before each reference (holds it while a test sends
  /// states). Empty in the node.
  std::function<void()> reference_decode_hook;
  std::string node_name = "arm-controller";
};

struct ControllerNodeCounters {
  std::int64_t cycles = 0;               ///< states processed (law evaluated or unarmed answer)
  std::int64_t commands_sent = 0;        ///< including lockstep re-sends of a cached command
  std::int64_t command_resends = 0;      ///< lockstep re-sends answered from the cache
  std::int64_t states_missed = 0;        ///< gaps in the state seq
  std::int64_t state_jumps_refused = 0;  ///< states refused as a suspect seq jump (LiveSequence)
  std::int64_t state_resyncs = 0;   ///< plant sessions followed again below a jump (LiveSequence)
  std::int64_t inputs_refused = 0;  ///< malformed or invalid messages on any channel
  std::int64_t selects_answered = 0;
  std::int64_t statuses_sent = 0;
  std::int64_t lyapunov_sent = 0;
  std::int64_t state_timeouts = 0;           ///< times states stopped for --state-timeout
  std::int64_t law_faults = 0;               ///< the law threw or commanded a non-finite torque
  std::int64_t lyapunov_violations = 0;      ///< LYAPUNOV reports with CERT_VIOLATED
  std::int64_t guard_swap_refusals = 0;      ///< the guard's swap refused (asked again)
  std::int64_t objectives_accepted = 0;      ///< task objectives taken (bus and scenario)
  std::int64_t stalls_reported = 0;          ///< stall_event_t published (new stalls)
  std::int64_t stall_resends = 0;            ///< the same stall_event_t re-sent
  std::int64_t estimates_sent = 0;           ///< parameter_estimate_t published
  std::int64_t payloads_received = 0;        ///< plant_payload_t accepted (changes and re-sends)
  std::int64_t selects_unauthenticated = 0;  ///< selections refused for their tag (auth on)
  std::int64_t selects_replayed = 0;  ///< selections whose seq was not above the sender's last
  std::int64_t references_decoded_aside = 0;  ///< ARM_REFERENCEs decoded on the decoding thread
  std::int64_t references_busy = 0;           ///< refused: the decoding thread had a full queue
};

class ControllerNode {
 public:
  /// Throws std::invalid_argument for bad options (message says what to change) or if the
  /// initial law is refused (the refusal reason).
  ControllerNode(lcm::LCM& lcm, const model::RobotDescription& robot,
                 const ControllerNodeOptions& options);
  ~ControllerNode();
  ControllerNode(const ControllerNode&) = delete;
  ControllerNode& operator=(const ControllerNode&) = delete;

  /// Handles messages until request_stop(); publishes the status at its period on wall time in
  /// realtime and watches the state timeout. Returns 0, or 3 on a bus failure.
  int run();
  void request_stop() { stop_.store(true, std::memory_order_relaxed); }
  /// Realtime bookkeeping without blocking: the state timeout and the periodic status. run()
  /// calls it; a test driving the node from another loop may call it too.
  void poll();

  [[nodiscard]] const LawSwitch& law_switch() const { return *switch_; }
  [[nodiscard]] const ControllerNodeCounters& counters() const { return counters_; }
  [[nodiscard]] std::int64_t session() const { return session_; }
  [[nodiscard]] bool stale() const { return stale_; }
  [[nodiscard]] std::string banner() const;
  [[nodiscard]] std::string summary_line() const;

 private:
  struct Wire;

  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_select(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_reference(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  /// A prepared reference takes effect (or its refusal is published); `superseded`: a set point
  /// replaced the reference after it arrived, so only a refusal is still reported.
  void apply_reference(const std::string& channel, ReferenceResult result, bool superseded);
  /// The decoding thread's finished references, applied in arrival order.
  void collect_references();
  void on_objective(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_payload(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void publish_estimate();
  void check_stall();

  void handle_select(std::int64_t sender, std::int64_t request_id, int action,
                     const std::string& law, const ParameterValues& values);
  Reference reference_at(std::int64_t utime);
  void publish_command(bool armed, const Eigen::VectorXd& tau);
  void publish_lyapunov(const Reference& reference, bool swapped);
  void publish_status();
  /// Feeds the guard the report just decided; on a trip (or while its swap waits) holds the arm.
  void guard_report(const arm_msgs::lyapunov_report_t& report);
  /// The reference becomes the fixed set point `q` (drops a received trajectory).
  void hold_set_point(const Eigen::VectorXd& q);
  void refuse(const std::string& channel, const char* type, std::int64_t sender, std::int64_t seq,
              int reason, const std::string& field, const std::string& text);
  [[nodiscard]] double wall() const;  // [s] steady clock since construction
  [[nodiscard]] std::int64_t stamp() const;

  lcm::LCM& lcm_;
  ControllerNodeOptions options_;
  model::RobotDescription robot_;
  std::unique_ptr<LawSwitch> switch_;
  std::unique_ptr<Wire> wire_;
  std::vector<std::string> joint_names_;       // the robot's, in order (a reference must name them)
  std::unique_ptr<ReferenceDecoder> decoder_;  // realtime with async_reference_bytes > 0
  std::uint64_t reference_generation_ = 0;     // +1 when a set point drops the reference
  // the newest reference on the decoding thread: its re-sends are skipped
  std::optional<wire::ReferenceKey> pending_key_;
  std::vector<lcm::Subscription*> subscriptions_;
  std::string ch_state_, ch_command_, ch_select_, ch_reference_, ch_status_, ch_lyapunov_,
      ch_refusal_, ch_objective_, ch_stall_, ch_payload_, ch_estimate_;
  model::Model truth_;  // the robot file's model + the plant's announced payload
  Eigen::Vector3d payload_com_ = Eigen::Vector3d::Zero();
  double payload_mass_ = 0.0;
  std::int64_t payload_sender_ = 0, payload_seq_ = -1;  // newest plant_payload_t taken
  ControllerNodeCounters counters_;
  JointState state_;           // newest state processed
  Eigen::VectorXd set_point_;  // reference when there is no trajectory
  std::optional<Reference> last_reference_;
  // A selection waiting for its time: one that arrived before the first state (apply_utime 0,
  // answered at the first state), a controller_select_t with apply_at_utime in the future, or a
  // scenario event. Kept in (apply_utime, arrival) order; applied in that order once due.
  struct Timed {
    std::int64_t apply_utime = 0;  // [us] state time (utime), or sim time with sim_clock
    bool sim_clock = false;        // a scenario event: due by arm_state_t.sim_utime
    bool from_bus = false;         // counts against kMaxScheduled
    bool set_point = false;        // a set-point event (else a selection)
    std::shared_ptr<const planner::Objective> objective;  // an objective event
    std::int64_t sender = 0, request_id = 0;
    int action = 0;
    std::string law;
    ParameterValues values;
    Eigen::VectorXd q;  // set-point events
    std::string origin;
  };
  void schedule(Timed t);
  void apply_due(std::int64_t utime, std::int64_t sim_utime);
  [[nodiscard]] int bus_scheduled() const;
  std::vector<Timed> timed_;
  /// The newest selection seq from each sender (the last 64 senders; the least recently
  /// heard forgotten first), so that a duplicated or replayed selection is refused, never
  /// re-applied.
  static constexpr std::size_t kMaxSelectSenders = 64;
  messages::SenderSeqMemory select_seqs_{kMaxSelectSenders};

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
  LyapunovMonitor monitor_;
  RestDetector rest_;
  std::optional<CertificateGuard> guard_;
  Eigen::VectorXd guard_hold_;         // [rad] q at the trip (empty until then)
  std::int64_t guard_trip_utime_ = 0;  // [us] state time of the trip
  std::int64_t guard_swaps_ = 0;       // switch_->num_swaps() at the last report (or the trip)
  bool guard_settled_ = false;  // a law was swapped in after the trip (the guard's, or selected)
  std::optional<CertificateEnvelope> envelope_;  // of the current segment
  std::int64_t envelope_start_utime_ = 0;
  std::unique_ptr<ObjectiveInput> objectives_;
  StallDetector stall_;
  int last_request_result_ = 0;
  int state_flags_ = 0;
  std::atomic<bool> stop_{false};
  bool have_state_ = false;
  bool stale_ = false;
  bool faulted_ = false;
  bool lyapunov_break_ = false;
  bool envelope_due_ = true;        // V' must not be differenced across the next report
  bool objective_changed_ = false;  // V is not differenced across a change of objective
  bool robot_changed_ = false;      // ... nor across a payload the plant announced
};

}  // namespace arm::controller
