// PlannerCore without a bus: decoded requests, states and statuses in, the messages it would
// publish out (in order) through a recording PlannerPublisher. These are the arm-planner node's
// decisions; planner_node_memq_test checks the node on the bus with a plant and a controller.
// The shipped planar_2link robot, states made by the test.
#include "planner_core.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "arm/model/loaders.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/supervisor_event_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "two_link_state.hpp"

namespace arm::planner {
namespace {

using arm_msgs::plan_status_t;
using arm_msgs::planner_request_t;
using arm_msgs::refusal_t;

constexpr std::int64_t kTool = 99;  // the requests' sender

// Everything the core hands out, and the order of the kinds.
struct Recorder final : PlannerPublisher {
  std::vector<std::string> order;
  std::vector<plan_status_t> statuses;
  std::vector<arm_msgs::task_objective_t> objectives;
  std::vector<arm_msgs::controller_select_t> selects;
  std::vector<arm_msgs::reference_trajectory_t> trajectories;
  std::vector<refusal_t> refusals;
  void plan_status(const plan_status_t& m) override {
    order.emplace_back("PLAN_STATUS");
    statuses.push_back(m);
  }
  void objective(const arm_msgs::task_objective_t& m) override {
    order.emplace_back("ARM_OBJECTIVE");
    objectives.push_back(m);
  }
  void select(const arm_msgs::controller_select_t& m) override {
    order.emplace_back("CONTROLLER_SELECT");
    selects.push_back(m);
  }
  void trajectory(const arm_msgs::reference_trajectory_t& m) override {
    order.emplace_back("ARM_REFERENCE");
    trajectories.push_back(m);
  }
  void refusal(const refusal_t& m) override {
    order.emplace_back("REFUSAL");
    refusals.push_back(m);
  }
  void supervisor(const arm_msgs::supervisor_event_t& /*m*/) override {
    order.emplace_back("SUPERVISOR");
  }
};

model::RobotDescription two_link() {
  return model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
}

PlannerNodeOptions options() {
  PlannerNodeOptions o;
  o.prefix = "arm1";
  o.sender_id = 777;
  o.gradient_gains = {{"kd", {1.0}}};
  o.tracking_gains = {{"kp", {100.0}}, {"kd", {20.0}}};
  o.log = false;
  return o;
}

planner_request_t request(std::int64_t id, const std::string& method) {
  planner_request_t m{};
  m.sender_id = kTool;
  m.seq = id;
  m.request_id = id;
  m.method = method;
  m.execute = true;
  m.goal_kind = planner_request_t::GOAL_TASK_POSITION;
  m.goal_quaternion[0] = 1.0;
  m.time_limit = 2.0;
  return m;
}

arm_msgs::controller_status_t status(const std::string& law) {
  arm_msgs::controller_status_t s{};
  s.sender_id = 5151;
  s.active_law = law;
  return s;
}

// An executed objective request is answered SUCCESS naming the objective it published; the
// gradient law is selected (with the configured gains) only once a status shows another law
// runs, and not again once one shows it active.
TEST(PlannerCore, AnObjectiveRequestPublishesItsObjectiveAndSelectsTheGradientLawAtTheStatus) {
  Recorder out;
  PlannerCore core(two_link(), options(), out);
  core.state(controller::test::two_link_state_from(4242, 10));
  planner_request_t m = request(1, "objective");
  m.goal_position[1] = 0.25;
  m.goal_position[2] = 0.25;
  core.request(m);
  ASSERT_EQ(out.statuses.size(), 1U);
  EXPECT_EQ(out.statuses[0].result, plan_status_t::RESULT_SUCCESS) << out.statuses[0].reason;
  EXPECT_TRUE(out.statuses[0].executed);
  EXPECT_EQ(out.statuses[0].objective_id, 1);
  ASSERT_EQ(out.objectives.size(), 1U);
  EXPECT_EQ(out.objectives[0].version, out.statuses[0].objective_version);
  EXPECT_TRUE(out.selects.empty()) << "selected before any status said which law runs";
  core.status(status("pd_gravity"));
  ASSERT_EQ(out.selects.size(), 1U);
  EXPECT_EQ(out.selects[0].law_name, "gradient");
  EXPECT_EQ(out.selects[0].param_names, (std::vector<std::string>{"kd"}));
  core.status(status("gradient"));
  EXPECT_EQ(out.selects.size(), 1U);
  EXPECT_EQ(core.counters().requests, 1);
}

// Failures are answered with their reason and publish nothing else; bytes that did not decode
// are a refusal on the request channel.
TEST(PlannerCore, BadRequestsAreAnsweredWithTheReasonAndUndecodableOnesRefused) {
  Recorder out;
  PlannerCore core(two_link(), options(), out);
  core.state(controller::test::two_link_state_from(4242, 10));
  planner_request_t anonymous = request(1, "objective");
  anonymous.sender_id = 0;
  core.request(anonymous);
  core.request(request(2, "no_such_method"));
  planner_request_t wrong_start = request(3, "objective");
  wrong_start.num_start_joints = 3;
  wrong_start.q_start = {0.0, 0.0, 0.0};
  core.request(wrong_start);
  core.request_undecodable("fingerprint 0x1 is not planner_request_t's");
  ASSERT_EQ(out.statuses.size(), 3U);
  for (const auto& s : out.statuses) EXPECT_EQ(s.result, plan_status_t::RESULT_INVALID_REQUEST);
  EXPECT_NE(out.statuses[0].reason.find("must be > 0"), std::string::npos)
      << out.statuses[0].reason;
  EXPECT_NE(out.statuses[1].reason.find("unknown method"), std::string::npos);
  EXPECT_NE(out.statuses[2].reason.find("num_start_joints is 3"), std::string::npos);
  ASSERT_EQ(out.refusals.size(), 1U);
  EXPECT_EQ(out.refusals[0].reason_code, refusal_t::REASON_DECODE_FAILED);
  EXPECT_EQ(out.refusals[0].channel, "arm1/PLANNER_REQUEST");
  EXPECT_TRUE(out.objectives.empty() && out.selects.empty() && out.trajectories.empty());
  EXPECT_EQ(core.counters().requests_refused, 3);
  EXPECT_EQ(core.counters().inputs_refused, 1);
}

// An executed OMPL plan: the PLAN_STATUS answer goes out before the trajectory it announces
// (a small datagram behind a multi-megabyte trajectory was lost at receivers still reading it),
// and the tracking law is selected (a status showed another law).
TEST(PlannerCore, TheAnswerGoesOutBeforeTheTrajectoryItAnnounces) {
  Recorder out;
  PlannerCore core(two_link(), options(), out);
  core.status(status("pd_gravity"));
  core.state(controller::test::two_link_state_from(4242, 10));
  planner_request_t m = request(1, "RRTConnect");
  m.goal_kind = planner_request_t::GOAL_JOINT;
  m.num_joints = 2;
  m.q_goal = {1.2, -0.8};
  core.request(m);
  ASSERT_EQ(out.statuses.size(), 1U);
  ASSERT_EQ(out.statuses[0].result, plan_status_t::RESULT_SUCCESS) << out.statuses[0].reason;
  EXPECT_EQ(out.statuses[0].trajectory_version, 0);
  ASSERT_EQ(out.trajectories.size(), 1U);
  EXPECT_EQ(out.trajectories[0].version, 0);
  const auto at = [&](const std::string& kind) {
    return std::find(out.order.begin(), out.order.end(), kind) - out.order.begin();
  };
  EXPECT_LT(at("PLAN_STATUS"), at("ARM_REFERENCE"))
      << "the trajectory went out before the answer announcing it";
  ASSERT_EQ(out.selects.size(), 1U);
  EXPECT_EQ(out.selects[0].law_name, "computed_torque");
}

}  // namespace
}  // namespace arm::planner
