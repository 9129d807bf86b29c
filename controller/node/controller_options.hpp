// What the arm-controller is told (ControllerNodeOptions: its configuration, ControllerConfig in
// controller_config.hpp, plus the schedule and the node's transport settings) and what it counts
// (ControllerNodeCounters). The core (controller_core.hpp) reads the options' decisions; the
// node (controller_node.hpp) reads the channel prefix, the queue capacity and the reference
// thread's settings.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/certificate.hpp"
#include "arm/controller/certificate_guard.hpp"
#include "arm/controller/control_law.hpp"
#include "arm/controller/lyapunov_monitor.hpp"
#include "arm/controller/registry.hpp"
#include "arm/controller/stall_detector.hpp"
#include "arm/messages/message_auth.hpp"
#include "arm/model/model.hpp"
#include "arm/task/objective.hpp"
#include "controller_config.hpp"
#include "parameter_estimate_wire.hpp"
#include "selection_schedule.hpp"

namespace arm::controller {

enum class ControllerClock { kLockstep, kRealtime };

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
  std::vector<double> set_point;                     ///< [rad], one per joint
  std::shared_ptr<const task::Objective> objective;  ///< kObjective (validated by the node)
  std::string origin;  ///< where it came from, for messages ("scenario.yaml: events[2]")
};

/// The controller's configuration (controller_config.hpp: the scenario's `controller:` section,
/// the flags) and what the node is told at start besides.
struct ControllerNodeOptions : ControllerConfig {
  std::string prefix;  ///< channel prefix; "" = the robot's name (the scenario's `prefix`)
  ControllerClock clock = ControllerClock::kRealtime;  ///< the scenario's `clock`
  double dt = 1e-3;  ///< [s] the control period laws are told (the scenario's `plant.dt`)
  std::vector<ScheduledEvent> schedule;  ///< timed events (any order; applied in time order)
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

/// Throws std::invalid_argument naming the option (and what to change) when `o` cannot be used
/// on `robot`: ControllerConfig::validate (naming the scenario key), the control period and the
/// channel prefix. `o.prefix` must be resolved (the robot's name when none was given).
void check_controller_options(const ControllerNodeOptions& o, const model::Model& robot);

/// The initial --law (at the first state) and the scenario's events (at their time) as timed
/// requests, each checked now (law known, gains valid on `context`, set point sized and finite,
/// objective valid on `robot`); throws std::invalid_argument naming where a bad one came from.
/// `session`: the controller's, the sender of scenario events.
std::vector<TimedRequest> initial_requests(const ControllerNodeOptions& o,
                                           const ControlContext& context, const model::Model& robot,
                                           std::int64_t session);

}  // namespace arm::controller
