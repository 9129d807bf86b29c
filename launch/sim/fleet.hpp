// Many arms on one bus in one process: N copies of a scenario's controller, planner (optional)
// and plant nodes on one lcm::LCM (memq:// in arm-sim --arms), arm i on the channel prefix
// "<scenario prefix>_<i>", driven in lockstep by one thread that polls every plant in turn and
// dispatches the bus between polls. Each arm may have its own set point and initial posture.
// What an arm does depends only on its own messages: the nodes of arm i subscribe to arm i's
// channels alone, so no arm sees another's traffic (tests/launch/fleet_memq_test.cpp checks it).
#pragma once

#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "controller_node.hpp"
#include "planner_node.hpp"
#include "plant_node.hpp"

namespace arm::launch {

/// What differs between the arms of a fleet.
struct FleetArm {
  std::string prefix;             ///< channel prefix; "" = fleet_prefix(scenario, index)
  std::vector<double> set_point;  ///< [rad] controller set point; empty = the scenario's
  std::vector<double> initial_q;  ///< [rad] plant's initial posture; empty = the scenario's
};

struct FleetOptions {
  bool planners = true;  ///< a planner node per arm (as arm-sim runs one)
  bool log = false;      ///< the nodes' stderr lines (refusals, swaps)
  /// Session ids: arm i's controller, planner and plant get base + 10 i + 1, + 2, + 3; 0 = random.
  std::int64_t base_sender_id = 0;
  double progress_interval = 0.0;  ///< [s] wall time between the first plant's progress lines
};

/// "<scenario prefix>_<index>": arm index's channel prefix, also used by arm-launch --arms.
std::string fleet_prefix(const Scenario& s, int index);

/// Parses "I:q1,q2,..." (arm index, then one value per joint, radians) into (I, q); throws
/// std::invalid_argument naming the text and what is wrong.
std::pair<int, std::vector<double>> parse_arm_values(const std::string& text, int arms, int dof);

class Fleet {
 public:
  /// Builds arms.size() arms of scenario `s` (lockstep is forced: one thread drives all plants).
  /// Throws what the nodes throw (bad options, with the arm's prefix in the message).
  Fleet(lcm::LCM& lcm, const Scenario& s, const std::vector<FleetArm>& arms,
        const FleetOptions& options = {});
  ~Fleet();
  Fleet(const Fleet&) = delete;
  Fleet& operator=(const Fleet&) = delete;

  /// Steps every plant until each has run the scenario's duration (or request_stop()), then
  /// delivers what is still queued. Returns 0, or 3 after a node failure it printed.
  int run();
  /// Safe from a signal handler.
  void request_stop();

  [[nodiscard]] int size() const { return static_cast<int>(plants_.size()); }
  [[nodiscard]] const std::string& prefix(int i) const;
  plant::PlantNode& plant(int i) { return *plants_.at(static_cast<std::size_t>(i)); }
  controller::ControllerNode& controller(int i) {
    return *controllers_.at(static_cast<std::size_t>(i));
  }
  /// Plant steps of all arms together.
  [[nodiscard]] std::int64_t total_steps() const;

 private:
  lcm::LCM& lcm_;
  std::vector<std::string> prefixes_;
  std::vector<std::unique_ptr<controller::ControllerNode>> controllers_;
  std::vector<std::unique_ptr<planner::PlannerNode>> planners_;
  std::vector<std::unique_ptr<plant::PlantNode>> plants_;
};

}  // namespace arm::launch
