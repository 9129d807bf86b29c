// The arm-plant node: subscribes to <prefix>/ARM_COMMAND, <prefix>/SIM_CONTROL and
// <prefix>/ARM_OBJECTIVE (task objectives: their obstacles) on an lcm::LCM it is given, checks
// the counts and decodes, hands each message to its PlantCore
// (plant_core.hpp: every decision, the watchdog, stepping, the states) and publishes what the
// core puts out on <prefix>/ARM_STATE, <prefix>/REFUSAL and <prefix>/PLANT_PAYLOAD. It owns the
// waiting: the wall-clock ticks of realtime, the wait for an answer in lockstep. main() only
// parses the command line. Tests construct it over memq:// and drive it in-process.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "arm/model/loaders.hpp"
#include "arm/plant/plant.hpp"
#include "arm/plant/plant_options.hpp"
#include "command_gate.hpp"
#include "plant_core.hpp"

namespace lcm {
class LCM;
struct ReceiveBuffer;
class Subscription;
}  // namespace lcm

namespace arm::plant {

/// The core's options and the node's own: channels, LCM's queue, what it prints.
struct PlantNodeOptions : PlantCoreOptions {
  std::string prefix;        ///< channel prefix; "" = the robot's name
  bool log_refusals = true;  ///< print the first refusals per channel on stderr
  /// [s] wall time between progress lines on stderr ("arm-plant: progress: t = ..."); 0 = none
  double progress_interval = 0.0;
  /// LCM's receive queue for ARM_COMMAND [messages] (LCM's own default is 30, 30 ms at 1 kHz:
  /// a node descheduled that long lost commands silently; 1000 is 1 s)
  int command_queue_capacity = 1000;
};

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
  [[nodiscard]] std::int64_t session() const { return core_->session(); }
  /// This start's arm_state_t.session_nonce; commands must echo it (CommandGate check 7).
  [[nodiscard]] std::int64_t nonce() const { return core_->nonce(); }
  [[nodiscard]] const Plant& plant() const { return core_->plant(); }
  [[nodiscard]] const CommandGate& gate() const { return core_->gate(); }
  [[nodiscard]] const PlantCore& core() const { return *core_; }
  [[nodiscard]] const std::string& state_channel() const { return ch_state_; }
  [[nodiscard]] const std::string& command_channel() const { return ch_command_; }
  [[nodiscard]] const std::string& sim_control_channel() const { return ch_sim_; }
  [[nodiscard]] const std::string& refusal_channel() const { return ch_refusal_; }
  [[nodiscard]] const std::string& payload_channel() const { return ch_payload_; }
  [[nodiscard]] const std::string& objective_channel() const { return ch_objective_; }
  /// One line for stderr at start: robot, clock, dt, session, channels, watchdog.
  [[nodiscard]] std::string banner() const;

 private:
  class Publisher;  // the core's outputs onto the bus (LCM message buffers kept out of here)

  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_sim_control(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_objective(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  int run_lockstep();
  int run_realtime();
  void drain(int limit = 100000);  // handles what is already queued, at most `limit` messages
  void wait_and_handle(double deadline);
  void report_progress();
  [[nodiscard]] double now() const;  // [s] steady clock since construction

  // (8-byte members first, flags last: no padding holes)
  lcm::LCM& lcm_;
  PlantNodeOptions options_;
  std::string ch_state_, ch_command_, ch_sim_, ch_refusal_, ch_payload_, ch_objective_;
  std::unique_ptr<Publisher> publisher_;
  std::unique_ptr<PlantCore> core_;
  std::vector<lcm::Subscription*> subscriptions_;
  double start_wall_ = 0.0;
  double last_progress_wall_ = 0.0;
  std::int64_t last_progress_steps_ = 0;
  std::int64_t realtime_overruns_ = 0;

  std::atomic<bool> stop_{false};
  bool warned_behind_ = false;
  bool failed_ = false;  // the bus failed (the core's own failures: core_->failed())
};

}  // namespace arm::plant
