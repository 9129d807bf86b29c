// The arm-plant's core: what the node does with each message it receives, without the bus. It
// judges decoded commands (authentication, then the CommandGate), applies sim controls (pause,
// step, reset, set-state, payload), runs the watchdog, steps the Plant in either clock and fills
// the states, refusals and payload announcements the node publishes. Its outputs go, in
// publication order, to a PlantPublisher: the node's encodes and publishes them, armlog resim's
// keeps the encoded states to compare them with a log's.
//
// Inputs are decoded messages (the node checks the counts and decodes, and tells the core about
// what did not decode). Time comes from PlantClocks, so the node reads the wall clock and resim
// reads sim time. Not thread-safe: one thread calls every method.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "arm/messages/message_auth.hpp"
#include "arm/model/data.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/plant.hpp"
#include "arm/plant/plant_options.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "command_gate.hpp"

namespace arm_msgs {
class arm_command_t;
class sim_control_t;
class task_objective_t;
}  // namespace arm_msgs

namespace arm::task {
struct Objective;
}  // namespace arm::task

namespace arm::plant {

/// A scenario's payload event: at the first step from a state whose sim time is at or after
/// `at`, the plant's payload becomes `mass` at `com` (Plant::set_payload).
struct PayloadEvent {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< [m] in the last body's frame
  double at = 0.0;                                ///< [s] sim time
  double mass = 0.0;                              ///< [kg]
  std::string origin;  ///< where it came from, for messages ("x.yaml: events[1]")
};

/// A scenario's objective or task event as the plant's world: at the first step from a state
/// whose sim time is at or after `at`, the contact obstacles become `obstacles`
/// (Plant::set_obstacles), as the controller's objective (an objective event) or the planner's
/// (a task event) changes then.
struct ObstacleEvent {
  double at = 0.0;                         ///< [s] sim time
  std::int64_t objective_id = 0;           ///< the event's objective id (task_objective_t's)
  int objective_version = 0;               ///< and its version
  std::vector<ContactObstacle> obstacles;  ///< the objective's, base frame
  std::string origin;  ///< where it came from, for messages ("x.yaml: events[1]")
};

/// What the core decides with. PlantNodeOptions adds the node's bus settings.
struct PlantCoreOptions {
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
  /// payload events in any order (applied in time order); checked at construction
  std::vector<PayloadEvent> payloads;
  /// the scenario's objective and task events after the start (the one in force at t = 0 is
  /// PlantOptions::contact.obstacles), in any order (applied in time order); checked at
  /// construction
  std::vector<ObstacleEvent> obstacle_events;
  /// [s] sim time between re-sends of <prefix>/PLANT_PAYLOAD while it does not change
  double payload_resend_period = 1.0;
  /// Authentication (off when empty): commands must carry the HMAC-SHA256 tag of this key
  /// (arm/messages/message_auth.hpp); unsigned, forged or altered ones are refused with
  /// REASON_UNAUTHENTICATED and counted, before the command gate sees them.
  std::optional<messages::AuthKey> auth_key;
  std::string node_name = "arm-plant";
  /// where watchdog trips and failures are printed; nullptr = nowhere (failures stay readable
  /// in PlantCore::error())
  std::FILE* log = stderr;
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
  std::int64_t payload_changes = 0;   ///< payloads set (bus and scenario)
  std::int64_t payload_messages = 0;  ///< plant_payload_t published (re-sends included)
  /// task objectives from the bus whose obstacles the plant took (realtime; re-sends excluded)
  std::int64_t objectives_applied = 0;
  /// valid task objectives from the bus not taken: lockstep follows the scenario's events only
  std::int64_t objectives_ignored = 0;
  std::int64_t objectives_refused = 0;  ///< task objectives refused (undecodable or malformed)
  std::int64_t obstacle_changes = 0;    ///< times the contact obstacles changed (bus and scenario)
  std::int64_t realtime_overruns = 0;   ///< times the loop fell > 0.1 s behind and resynchronised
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

/// The contact obstacles of `objective` (obstacle_t's convention: the shape's frame at its
/// centroid, base frame), in its order, exact duplicates (same id, shape, size and pose) left out.
std::vector<ContactObstacle> contact_obstacles(const task::Objective& objective);

/// Where the core's outputs go, one call per message, in the order they are to be published.
class PlantPublisher {
 public:
  virtual ~PlantPublisher() = default;
  /// A new state; false if it could not be published (the core then reports a failure).
  virtual bool state(const arm_msgs::arm_state_t& s) = 0;
  /// The newest state() again, unchanged (a lockstep re-send).
  virtual void state_again() = 0;
  /// The payload in force; published before the state it holds for.
  virtual void payload(const arm_msgs::plant_payload_t& m) = 0;
  /// A refused command or sim control; num_refused counts the refusals on its channel.
  virtual void refusal(const arm_msgs::refusal_t& m) = 0;
};

/// The clocks the core reads.
struct PlantClocks {
  /// [s] monotonic: the gate's timeouts, the lockstep re-send interval. The node's is the
  /// steady clock since its start; resim's is sim time.
  std::function<double()> steady;
  /// [us] since 1970: realtime stamps (lockstep stamps are sim time)
  std::function<std::int64_t()> utime;
};

/// The channels the core names in refusals (and signs commands for: authentication binds the
/// tag to the channel).
struct PlantCoreChannels {
  std::string command;      ///< <prefix>/ARM_COMMAND
  std::string sim_control;  ///< <prefix>/SIM_CONTROL
  std::string objective;    ///< <prefix>/ARM_OBJECTIVE (task objectives: the obstacles)
};

class PlantCore {
 public:
  /// Builds the plant at its initial state. Throws PlantError (bad robot or plant options) or
  /// std::invalid_argument (bad core options, with a message that says what to change).
  /// `nonce`: this start's session_nonce when it is known (resim takes the logged one); without
  /// it the nonce is chosen as PlantCoreOptions::sender_id says.
  PlantCore(const model::RobotDescription& robot, const PlantOptions& plant_options,
            const PlantCoreOptions& options, PlantCoreChannels channels, PlantClocks clocks,
            PlantPublisher& publisher, std::optional<std::int64_t> nonce = std::nullopt);
  PlantCore(const PlantCore&) = delete;
  PlantCore& operator=(const PlantCore&) = delete;

  // --- inputs

  /// A decoded command: authentication (when a key is set), then the gate; an accepted armed
  /// command's values are held for the next steps. Refusals go to the publisher.
  void command(const arm_msgs::arm_command_t& msg);
  /// A command that did not decode (`why`: what was wrong with its bytes): refused and counted
  /// before the gate.
  void command_undecodable(const std::string& why);
  /// A decoded sim control: checked and applied, or refused. A reset or set-state in lockstep
  /// publishes the new state at once.
  void sim_control(const arm_msgs::sim_control_t& msg);
  /// A sim control that did not decode.
  void sim_control_undecodable(const std::string& why);
  /// A decoded task objective (the node has checked its counts): refused if malformed (sender,
  /// conversion and validation against the robot as the controller's ObjectiveInput does them,
  /// more than kMaxContactObstacles obstacles, an obstacle the plant cannot build); ignored as a
  /// re-send by the controller's version rule (the same sender and objective_id at a version not
  /// above the one in force). Realtime: its obstacles become the plant's at once (between
  /// steps). Lockstep: counted as ignored, the obstacles follow the scenario's events only (a
  /// bus message reaches the plant at no fixed step; plant/README.md, "Contact").
  void objective(const arm_msgs::task_objective_t& msg);
  /// A task objective that did not decode (`why`): refused and counted.
  void objective_undecodable(const std::string& why);

  // --- stepping

  /// Publishes a new state (and the payload first when it is due); false after a failure
  /// (printed, in error()): a non-finite measurement or a publisher that failed.
  [[nodiscard]] bool publish_state();
  /// Lockstep: if the pending state has its accepted answer and the plant may step (not paused,
  /// or a step budget left), steps once and publishes the new state. False after a failure.
  [[nodiscard]] bool step_if_answered(bool* stepped = nullptr);
  enum class Lockstep { kStepped, kWaiting, kDone, kFailed };
  /// Lockstep: step_if_answered(), else a re-send of the unanswered state once resend_interval
  /// has passed since it was (re-)sent; kDone after `duration`.
  [[nodiscard]] Lockstep poll_lockstep();
  /// Realtime, one tick of dt: the watchdog, a step (unless paused), and a state every
  /// decimation() ticks and after the last step. False after a failure.
  [[nodiscard]] bool realtime_tick();

  // --- what it holds

  [[nodiscard]] bool done() const { return max_steps_ > 0 && plant_.step_count() >= max_steps_; }
  /// Steps `duration` makes (0: no end).
  [[nodiscard]] std::int64_t max_steps() const { return max_steps_; }
  [[nodiscard]] bool failed() const { return failed_; }
  /// The failure that stopped the core ("" while none).
  [[nodiscard]] const std::string& error() const { return error_; }
  /// Lockstep: the steady clock's time when the pending state was last (re-)sent.
  [[nodiscard]] double last_publish_time() const { return last_publish_wall_; }
  [[nodiscard]] bool answered() const { return answer_ready_; }
  [[nodiscard]] std::int64_t state_seq() const { return state_seq_; }
  [[nodiscard]] std::int64_t session() const { return session_; }
  [[nodiscard]] std::int64_t nonce() const { return nonce_; }
  [[nodiscard]] int decimation() const { return decimation_; }
  [[nodiscard]] const Plant& plant() const { return plant_; }
  [[nodiscard]] const CommandGate& gate() const { return gate_; }
  [[nodiscard]] const PlantCoreOptions& options() const { return options_; }
  [[nodiscard]] PlantNodeSummary summary() const;
  /// The text of the newest refusal ("" before the first).
  [[nodiscard]] const std::string& last_refusal() const { return last_refusal_; }

 private:
  void refuse(bool on_command, const char* type_name, std::int64_t sender, std::int64_t seq,
              Reason reason, const std::string& field, const std::string& text);
  void apply_reset(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  void apply_due_payloads();
  void apply_due_obstacles();
  /// Makes `obstacles` the plant's (false if the plant refused them: `why` says why).
  bool take_obstacles(const std::vector<ContactObstacle>& obstacles, const std::string& from,
                      std::string* why);
  void refuse_objective(std::int64_t sender, std::int64_t seq, Reason reason,
                        const std::string& field, const std::string& text);
  void send_refusal(const std::string& channel, std::int64_t count, const char* type_name,
                    std::int64_t sender, std::int64_t seq, Reason reason, const std::string& field,
                    const std::string& text);
  void publish_payload();
  void capture_hold_if_engaged();
  void note_watchdog_trip();  // hold where the arm is, log the first trips
  bool step_once();           // false on a failure (already printed)
  void fail(const std::string& text);
  void resend_state();
  [[nodiscard]] bool can_step() const { return !paused_ || step_budget_ > 0; }
  [[nodiscard]] std::int64_t stamp() const;  // utime for messages: sim time or wall time
  [[nodiscard]] double now() const { return clocks_.steady(); }
  [[nodiscard]] PlantView view() const;

  // (8-byte members first, flags last: no padding holes)
  PlantCoreOptions options_;
  PlantCoreChannels channels_;
  PlantClocks clocks_;
  PlantPublisher& publisher_;
  Plant plant_;
  model::Data data_;
  CommandGate gate_;
  arm_msgs::arm_state_t state_;
  arm_msgs::refusal_t refusal_;
  arm_msgs::plant_payload_t payload_;
  std::vector<PayloadEvent> payloads_;          // scenario events not yet applied, in time order
  std::vector<ObstacleEvent> obstacle_events_;  // likewise
  Eigen::VectorXd q_initial_, q_hold_;
  Input held_input_;  // the held armed command's values
  Input step_input_;  // scratch
  std::vector<std::pair<std::int64_t, std::int64_t>> sim_senders_;  // sim control: sender, last seq
  PlantNodeSummary summary_;
  std::string error_, last_refusal_;

  std::int64_t session_ = 0;
  std::int64_t nonce_ = 0;
  std::int64_t max_steps_ = 0;  // 0: forever
  std::uint64_t hold_epoch_ = 0;
  double last_publish_wall_ = 0.0;  // lockstep: when the pending state was (re-)sent
  std::int64_t step_budget_ = 0;    // ACTION_STEP steps left while paused
  std::int64_t tick_ = 0;           // realtime ticks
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
  // the objective whose obstacles are in force (the version rule): sender 0 before the first
  std::int64_t objective_sender_ = 0, objective_id_ = 0;
  int objective_version_ = -1;
  int decimation_ = 1;  // realtime: publish every this many ticks
  int applied_mode_ = 0;

  bool answer_ready_ = false;  // lockstep: the pending state has its accepted answer
  bool paused_ = false;
  bool reset_flag_ = false;
  bool refused_since_publish_ = false;
  bool failed_ = false;
  bool payload_due_ = true;  // publish plant_payload_t with the next state
};

}  // namespace arm::plant
