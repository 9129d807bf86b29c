// The arm-plant node's loop: subscribes to <prefix>/ARM_COMMAND and <prefix>/SIM_CONTROL on an
// lcm::LCM it is given, judges commands with the CommandGate, steps the Plant, publishes
// <prefix>/ARM_STATE and <prefix>/REFUSAL. No physics and no acceptance rules live here; main()
// only parses the command line. Tests construct it over memq:// and drive it in-process.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arm/messages/message_auth.hpp"
#include "arm/model/data.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/plant.hpp"
#include "arm/plant/plant_options.hpp"
#include "command_gate.hpp"

namespace lcm {
class LCM;
struct ReceiveBuffer;
class Subscription;
}  // namespace lcm

namespace arm::plant {

/// A scenario's payload event: at the first step from a state whose sim time is at or after
/// `at`, the plant's payload becomes `mass` at `com` (Plant::set_payload).
struct PayloadEvent {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< [m] in the last body's frame
  double at = 0.0;                                ///< [s] sim time
  double mass = 0.0;                              ///< [kg]
  std::string origin;  ///< where it came from, for messages ("x.yaml: events[1]")
};

struct PlantNodeOptions {
  std::string prefix;  ///< channel prefix; "" = the robot's name
  ClockMode clock = ClockMode::kRealtime;
  double publish_rate = 0.0;      ///< [Hz] realtime state rate; 0 = every step (1/dt)
  double watchdog_timeout = 0.1;  ///< [s] wall time
  /// [s] realtime: commands answering a state published longer ago than this are refused as
  /// late (CommandGate check 10) and do not feed the watchdog; 0 = no limit. Lockstep: unused.
  double max_command_age = 0.02;
  /// [commands] a command whose seq is more than this above the last accepted from a live
  /// controller session is refused until the next one follows it (CommandGate check 8); >= 1
  std::int64_t max_command_jump = 1000;
  double duration = 0.0;          ///< [s] sim time to run; 0 = until stopped
  double resend_interval = 0.05;  ///< [s] lockstep: wall time before state k is re-sent
  std::vector<double> initial_q;  ///< [rad]; empty = each joint at 0 clamped into its range
  /// where initial_q came from, for error messages ("--initial-q", "x.yaml: initial_q")
  std::string initial_q_origin = "initial_q";
  /// session id; 0 = random (62 bits). The start's session_nonce is random too, except in
  /// lockstep with a fixed id (see fixed_session_nonce).
  std::int64_t sender_id = 0;
  bool log_refusals = true;  ///< print the first refusals per channel on stderr
  /// [s] wall time between progress lines on stderr ("arm-plant: progress: t = ..."); 0 = none
  double progress_interval = 0.0;
  /// payload events in any order (applied in time order); checked at construction
  std::vector<PayloadEvent> payloads;
  /// [s] sim time between re-sends of <prefix>/PLANT_PAYLOAD while it does not change
  double payload_resend_period = 1.0;
  /// Authentication (off when empty): commands must carry the HMAC-SHA256 tag of this key
  /// (arm/messages/message_auth.hpp); unsigned, forged or altered ones are refused with
  /// REASON_UNAUTHENTICATED and counted, before the command gate sees them.
  std::optional<messages::AuthKey> auth_key;
  /// LCM's receive queue for ARM_COMMAND [messages] (LCM's own default is 30, 30 ms at 1 kHz:
  /// a node descheduled that long lost commands silently; 1000 is 1 s)
  int command_queue_capacity = 1000;
  std::string node_name = "arm-plant";
};

struct PlantNodeSummary {
  std::int64_t steps = 0;
  std::int64_t states_published = 0;  ///< new states (not counting re-sends)
  std::int64_t state_resends = 0;     ///< lockstep re-sends of an unanswered state
  std::int64_t commands_applied = 0;
  std::int64_t commands_refused = 0;          ///< including undecodable and unauthenticated ones
  std::int64_t commands_unauthenticated = 0;  ///< refused for their tag (auth_key set)
  std::int64_t commands_ignored = 0;          ///< lockstep re-sends of an accepted command
  std::int64_t watchdog_trips = 0;
  std::int64_t command_jumps_refused = 0;  ///< refused as a suspect seq jump (gate check 8)
  std::int64_t command_resyncs = 0;        ///< sessions taken again below a forged jump
  std::int64_t sim_controls_applied = 0;
  std::int64_t sim_controls_refused = 0;
  std::int64_t payload_changes = 0;    ///< payloads set (bus and scenario)
  std::int64_t payload_messages = 0;   ///< plant_payload_t published (re-sends included)
  std::int64_t realtime_overruns = 0;  ///< times the loop fell > 0.1 s behind and resynchronised
};

/// The session_nonce of a lockstep plant with a fixed `sender_id`: a digest of the id and of the
/// start configuration (robot name and joints, dt, substeps, motors, initial q), so two equal
/// runs publish identical states, while a start with another configuration gets another nonce.
/// Every other start draws a random one (messages::random_nonce).
std::int64_t fixed_session_nonce(std::int64_t sender_id, const Plant& plant,
                                 const Eigen::VectorXd& q_initial);

/// "q[1] = nan" for the first non-finite entry of a measurement the node would publish, or "" if
/// all are finite. Without the motor layer the motor-side entries are NaN by contract and skipped.
std::string describe_non_finite(const Measurement& m, bool motors);

/// Why `mass` [kg] at `com` [m] cannot be the plant's payload (the text starts with the field's
/// name, "payload_mass" or "payload_com"), or "" if Plant::set_payload accepts it.
std::string payload_problem(const Plant& plant, double mass, const Eigen::Vector3d& com);

class PlantNode {
 public:
  /// Builds the plant and subscribes. Throws PlantError (bad robot or options, with a message that
  /// says what to change) or std::invalid_argument (bad node options).
  PlantNode(lcm::LCM& lcm, const model::RobotDescription& robot, const PlantOptions& plant_options,
            const PlantNodeOptions& options);
  ~PlantNode();
  PlantNode(const PlantNode&) = delete;
  PlantNode& operator=(const PlantNode&) = delete;

  /// Runs until `duration` of sim time has been simulated (its last state published) or
  /// request_stop(). Returns 0, or 3 after a failure it printed (non-finite physics, bus error).
  int run();

  /// Safe from a signal handler and from other threads.
  void request_stop() { stop_.store(true, std::memory_order_relaxed); }

  /// Lockstep in steps, for a caller that drives several plants on one bus in one thread (the
  /// fleet of launch/sim/fleet.hpp): begin_lockstep() handles what is queued and publishes the
  /// first state (false after a failure it printed); each poll_lockstep() then steps once if the
  /// state is answered, re-sends it when resend_interval has passed unanswered, and never waits.
  /// The caller dispatches the bus between polls. run() in lockstep is exactly this loop with a
  /// wait on the bus when a poll returns kWaiting.
  enum class LockstepPoll { kStepped, kWaiting, kDone, kFailed };
  [[nodiscard]] bool begin_lockstep();
  [[nodiscard]] LockstepPoll poll_lockstep();

  [[nodiscard]] PlantNodeSummary summary() const;
  /// "arm-plant: 1000 steps (1.000 s sim), commands applied 1000 / refused 3, watchdog trips 0,
  /// ..."
  [[nodiscard]] std::string summary_line() const;
  [[nodiscard]] std::int64_t session() const { return session_; }
  /// This start's arm_state_t.session_nonce; commands must echo it (CommandGate check 7).
  [[nodiscard]] std::int64_t nonce() const { return nonce_; }
  [[nodiscard]] const Plant& plant() const { return *plant_; }
  [[nodiscard]] const CommandGate& gate() const { return gate_; }
  [[nodiscard]] const std::string& state_channel() const { return ch_state_; }
  [[nodiscard]] const std::string& command_channel() const { return ch_command_; }
  [[nodiscard]] const std::string& sim_control_channel() const { return ch_sim_; }
  [[nodiscard]] const std::string& refusal_channel() const { return ch_refusal_; }
  [[nodiscard]] const std::string& payload_channel() const { return ch_payload_; }
  /// One line for stderr at start: robot, clock, dt, session, channels, watchdog.
  [[nodiscard]] std::string banner() const;

 private:
  struct Wire;  // LCM message buffers (kept out of this header)

  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_sim_control(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  int run_lockstep();
  int run_realtime();
  void drain(int limit = 100000);  // handles what is already queued, at most `limit` messages
  void wait_and_handle(double deadline);
  bool step_once();      // false on a failure (already printed)
  bool publish_state();  // new state; false on a failure
  void resend_state();
  void refuse(const std::string& channel, const char* type_name, std::int64_t sender,
              std::int64_t seq, Reason reason, const std::string& field, const std::string& text);
  void apply_reset(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  void apply_due_payloads();
  void publish_payload();
  void capture_hold_if_engaged();
  void note_watchdog_trip();  // hold where the arm is, log the first trips
  void report_progress();
  [[nodiscard]] bool can_step() const;
  [[nodiscard]] bool done() const;
  [[nodiscard]] double now() const;          // [s] steady clock since construction
  [[nodiscard]] std::int64_t stamp() const;  // utime for messages: sim time or wall time
  [[nodiscard]] PlantView view() const;

  // (8-byte members first, flags last: no padding holes)
  lcm::LCM& lcm_;
  PlantNodeOptions options_;
  std::unique_ptr<Plant> plant_;
  model::Data data_;
  CommandGate gate_;
  std::unique_ptr<Wire> wire_;
  std::vector<lcm::Subscription*> subscriptions_;
  std::string ch_state_, ch_command_, ch_sim_, ch_refusal_, ch_payload_;
  std::vector<PayloadEvent> payloads_;  // scenario events not yet applied, in time order
  Eigen::VectorXd q_initial_, q_hold_;
  Input held_input_;  // the held armed command's values
  Input step_input_;  // scratch
  std::vector<std::pair<std::int64_t, std::int64_t>> sim_senders_;  // sim control: sender, last seq
  PlantNodeSummary summary_;

  std::int64_t session_ = 0;
  std::int64_t nonce_ = 0;
  double start_wall_ = 0.0;
  std::int64_t max_steps_ = 0;  // 0: forever
  std::uint64_t hold_epoch_ = 0;
  double last_publish_wall_ = 0.0;  // lockstep: when the pending state was (re-)sent
  double last_progress_wall_ = 0.0;
  std::int64_t last_progress_steps_ = 0;
  std::int64_t step_budget_ = 0;  // ACTION_STEP steps left while paused
  // what the last step applied (for the next state)
  std::int64_t applied_seq_ = -1, applied_sender_ = 0;
  std::int64_t state_seq_ = -1;  // seq of the newest state published
  std::int64_t refusal_seq_ = -1;
  std::int64_t payload_seq_ = -1;
  std::int64_t payload_since_utime_ = 0;  // [us] sim time the payload in force took effect
  std::int64_t payload_request_ = 0, payload_request_sender_ = 0;
  std::int64_t payload_sent_utime_ = 0;  // [us] sim time of the last plant_payload_t
  std::int64_t decode_refused_ = 0;      // commands that did not decode (not seen by the gate)
  std::int64_t unauthenticated_ = 0;     // commands refused for their tag (not seen by the gate)
  std::int64_t refused_on_command_ = 0, refused_on_sim_ = 0;
  int decimation_ = 1;  // realtime: publish every this many ticks
  int applied_mode_ = 0;

  std::atomic<bool> stop_{false};
  bool answer_ready_ = false;  // lockstep: the pending state has its accepted answer
  bool paused_ = false;
  bool reset_flag_ = false;
  bool refused_since_publish_ = false;
  bool warned_behind_ = false;
  bool failed_ = false;
  bool payload_due_ = true;  // publish plant_payload_t with the next state
};

}  // namespace arm::plant
