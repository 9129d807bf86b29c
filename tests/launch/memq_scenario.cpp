#include "memq_scenario.hpp"

#include <filesystem>
#include <stdexcept>

namespace arm::launch::testing {

namespace {
namespace fs = std::filesystem;
// LCM messages still queued after the plant's run are delivered up to this many handler calls
// (a bound: a run leaves a few status and estimate messages, never this many).
constexpr int kMaxDrain = 1000;
}  // namespace

MemqScenario::MemqScenario(const std::string& file_name, Planner planner,
                           const std::function<void(Scenario&)>& edit,
                           const std::function<void(model::RobotDescription&)>& plant_robot)
    : scenario_(load_scenario((fs::path(ARM_SHARE_DIR) / "scenarios" / file_name).string(),
                              (fs::path(ARM_SHARE_DIR) / "robots").string())) {
  if (!lcm_.good()) throw std::runtime_error("memq:// is not usable");
  if (edit) edit(scenario_);
  controller::ControllerNodeOptions copt;
  copt.sender_id = 5151;
  copt.log = false;
  copt = launch::controller_options(scenario_, copt);
  plant::PlantNodeOptions popt;
  popt.sender_id = 4242;
  popt.log_refusals = false;
  popt.resend_interval = 1.0;
  plant_options_ = launch::plant_node_options(scenario_, popt);
  controller_ =
      std::make_unique<controller::ControllerNode>(lcm_, scenario_.robot_description, copt);
  if (planner == Planner::kRun) {
    planner::PlannerNodeOptions nopt;
    nopt.sender_id = 5152;
    nopt.log = false;
    planner_options_ = launch::planner_options(scenario_, nopt);  // not the member
    planner_ =
        std::make_unique<planner::PlannerNode>(lcm_, scenario_.robot_description, planner_options_);
  }
  model::RobotDescription plant_description = scenario_.robot_description;
  if (plant_robot) plant_robot(plant_description);
  plant_ =
      std::make_unique<plant::PlantNode>(lcm_, plant_description, scenario_.plant, plant_options_);
}

MemqScenario::~MemqScenario() = default;

int MemqScenario::run() {
  const int rc = plant_->run();
  for (int k = 0; k < kMaxDrain && lcm_.handleTimeout(0) > 0; ++k) {
  }
  return rc;
}

std::string MemqScenario::channel(const std::string& name) const {
  return scenario_.channel_prefix() + "/" + name;
}

}  // namespace arm::launch::testing
