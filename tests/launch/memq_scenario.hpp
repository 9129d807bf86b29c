// A shipped scenario (launch/scenarios/<file>) run in one process: its controller, planner (if
// asked) and plant nodes on one memq:// bus, with their options built from the scenario as
// arm-sim builds them. The in-process scenario tests share this setup; they subscribe their
// recorders on lcm() before run().
#pragma once

#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>

#include "arm/launch/scenario.hpp"
#include "scenario_nodes.hpp"

namespace arm::launch::testing {

class MemqScenario {
 public:
  enum class Planner { kNone, kRun };

  /// Loads the scenario and constructs the nodes (controller, planner, plant, in that order).
  /// Session ids are fixed (controller 5151, planner 5152, plant 4242), node logs are off and
  /// the plant's lockstep re-send waits 1 s of wall time (a loaded machine is not a lost state).
  /// `edit` (if given) changes the loaded scenario before the nodes are built (a test's variant).
  /// `plant_robot` (if given) changes the plant's copy of the robot only: the physical arm differs
  /// from the model the controller holds, and nobody announces it (an unmodelled payload).
  /// `file_name` is relative to launch/scenarios, or an absolute path.
  explicit MemqScenario(const std::string& file_name, Planner planner = Planner::kNone,
                        const std::function<void(Scenario&)>& edit = {},
                        const std::function<void(model::RobotDescription&)>& plant_robot = {});
  ~MemqScenario();
  MemqScenario(const MemqScenario&) = delete;
  MemqScenario& operator=(const MemqScenario&) = delete;

  /// Runs the plant for the scenario's duration (its loop dispatches every node), then delivers
  /// what is still queued to the subscribers. Returns PlantNode::run()'s exit code.
  int run();

  [[nodiscard]] const Scenario& scenario() const { return scenario_; }
  lcm::LCM& lcm() { return lcm_; }
  /// "<prefix>/<name>", the scenario's channel `name`.
  [[nodiscard]] std::string channel(const std::string& name) const;
  [[nodiscard]] const plant::PlantNodeOptions& plant_options() const { return plant_options_; }
  [[nodiscard]] const planner::PlannerNodeOptions& planner_options() const {
    return planner_options_;
  }
  controller::ControllerNode& controller() { return *controller_; }
  plant::PlantNode& plant() { return *plant_; }

 private:
  Scenario scenario_;
  lcm::LCM lcm_{"memq://"};
  plant::PlantNodeOptions plant_options_;
  planner::PlannerNodeOptions planner_options_;
  std::unique_ptr<controller::ControllerNode> controller_;
  std::unique_ptr<planner::PlannerNode> planner_;
  std::unique_ptr<plant::PlantNode> plant_;
};

}  // namespace arm::launch::testing
