#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "arm/messages/decode.hpp"
#include "arm/model/loaders.hpp"
#include "arm/planner/objective_wire.hpp"
#include "arm/planner/request_objective.hpp"
#include "arm_msgs/obstacle_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "message_paths.hpp"
#include "objective_input.hpp"

namespace arm::fuzz {

namespace {

// The robot the controller and planner paths check against (2 joints: small, every check
// reachable). Loaded once; a harness process fuzzes one type.
const model::RobotDescription& robot() {
  static const model::RobotDescription r =
      model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
  return r;
}

int as_int(std::size_t size) { return static_cast<int>(size); }

// arm-controller, <prefix>/ARM_OBJECTIVE: ObjectiveInput::receive is the whole path (count
// check, decode, conversion, validation against the robot, version rule). Twice: the second
// is a re-send.
void controller_objective(const std::uint8_t* data, std::size_t size) {
  controller::ObjectiveInput input(robot().model);
  (void)input.receive(data, as_int(size));
  (void)input.receive(data, as_int(size));
}

// arm-planner, <prefix>/PLANNER_REQUEST: count check, decode, the node's start-size rule and,
// for the objective methods, objective_for_request. (OMPL methods plan a motion: not fuzzed,
// a plan takes up to time_limit seconds.)
void planner_request(const std::uint8_t* data, std::size_t size) {
  if (planner::wire::request_counts_problem(data, as_int(size))) return;
  const auto m = messages::decode<arm_msgs::planner_request_t>(data, as_int(size));
  if (!m) return;
  const model::Model& model = robot().model;
  if (m->sender_id <= 0 || m->request_id <= 0) return;
  if (!planner::is_objective_method(m->method)) return;
  if (m->num_start_joints != 0 && m->num_start_joints != model.dof()) return;
  Eigen::VectorXd start = Eigen::VectorXd::Zero(model.dof());
  if (m->num_start_joints > 0)
    start = Eigen::Map<const Eigen::VectorXd>(m->q_start.data(), m->num_start_joints);
  (void)planner::objective_for_request(*m, model, start);
}

void embedded_obstacle(const std::uint8_t* data, std::size_t size) {
  const auto m = messages::decode<arm_msgs::obstacle_t>(data, as_int(size));
  if (!m) return;
  std::vector<task::Obstacle> out;
  (void)planner::wire::obstacles_from_messages({*m}, 1, out);
}

}  // namespace

bool receive_model_message(std::string_view type, const std::uint8_t* data, std::size_t size) {
  if (size > kMaxPacket) return true;
  if (type == "task_objective_t") {
    controller_objective(data, size);
  } else if (type == "planner_request_t") {
    planner_request(data, size);
  } else if (type == "obstacle_t") {
    embedded_obstacle(data, size);
  } else {
    return false;
  }
  return true;
}

}  // namespace arm::fuzz
