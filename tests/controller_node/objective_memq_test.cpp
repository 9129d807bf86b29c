// Task objectives over the bus (<prefix>/ARM_OBJECTIVE) and stall events (<prefix>/ARM_STALL):
// the plant and controller nodes on one memq:// LCM with the gradient law of sec. 4.2.2 on the
// rigid 2-link arm. Its tool moves in the plane x = 0 about the shoulder at (0, 0, 0.6) m, reach
// 0.52 m.
#include <gtest/gtest.h>

#include <cmath>

#include "arm/model/kinematics.hpp"
#include "memq_fixture.hpp"

namespace arm::controller {
namespace {

using namespace memq_testing;  // NOLINT(google-build-using-namespace): the fixture's vocabulary

Eigen::Vector3d in_plane(double y, double z) { return {0.0, y, 0.6 + z}; }

task::Objective goal_objective(const model::Model& m, const Eigen::Vector3d& goal, std::int64_t id,
                               int version) {
  task::Objective o;
  o.id = id;
  o.version = version;
  o.goal_kind = task::GoalKind::kTaskPosition;
  o.goal_position = goal;
  o.tool = task::tool_point(m, "", Eigen::Vector3d::Zero());
  o.terms.push_back({task::TermKind::kEndpointQuadratic, task::Space::kTask, "goal", 50.0, {}});
  return o;
}

ControllerNodeOptions gradient_opts() {
  ControllerNodeOptions o = controller_opts();
  o.law = "gradient";
  o.parameters = {{"kd", {1.0}}};
  return o;
}

double tool_error(const model::Model& m, const arm_state_t& s, const Eigen::Vector3d& goal) {
  model::Data d(m);
  const Eigen::Vector2d q(s.q[0], s.q[1]);
  return (model::end_effector_pose(m, d, q).translation() - goal).norm();
}

// An objective published before the first state drives the arm to its goal; a higher version
// from the same sender redirects it while it moves (a lower one is a re-send: ignored); the
// status and the Lyapunov reports name the objective followed, and the command never jumps by
// more than the 10 N m swap bound between two cycles (the law blends a new gradient in).
TEST(ObjectiveMemq, ObjectivesOnTheBusDriveAndRedirectTheGradientLaw) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(10.0));
  ControllerNode controller(lcm, robot, gradient_opts());
  Observer obs(lcm);
  const Eigen::Vector3d first = in_plane(0.3, -0.2), second = in_plane(-0.25, -0.3);
  obs.objective(goal_objective(robot.model, first, 7, 0), 0);
  obs.script = [&](const arm_state_t& s) {
    if (s.seq == 5000) obs.objective(goal_objective(robot.model, second, 7, 1), 1);
    if (s.seq == 5100) obs.objective(goal_objective(robot.model, first, 7, 0), 2);  // stale
  };
  ASSERT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_GT(obs.states.size(), 10000U);
  EXPECT_LT(tool_error(robot.model, obs.states[4999], first), 2e-3);
  EXPECT_LT(tool_error(robot.model, obs.states.back(), second), 2e-3);
  EXPECT_EQ(controller.counters().objectives_accepted, 2);
  EXPECT_EQ(controller.counters().inputs_refused, 0);
  double jump = 0.0;
  for (std::size_t k = 1; k < obs.commands.size(); ++k) {
    for (int j = 0; j < 2; ++j)
      jump = std::max(jump, std::abs(obs.commands[k].value[j] - obs.commands[k - 1].value[j]));
  }
  EXPECT_LT(jump, 10.0);
  ASSERT_FALSE(obs.statuses.empty());
  EXPECT_EQ(obs.statuses.back().active_objective_id, 7);
  EXPECT_EQ(obs.statuses.back().active_objective_version, 1);
  ASSERT_FALSE(obs.reports.empty());
  EXPECT_EQ(obs.reports.back().objective_id, 7);
  EXPECT_EQ(obs.reports.back().status, lyapunov_report_t::CERT_CERTIFIED)
      << obs.reports.back().reason;
  EXPECT_TRUE(obs.stalls.empty());
}

// Malformed and invalid objectives are counted refusals that name the field; the arm runs on.
TEST(ObjectiveMemq, BadObjectivesAreRefusedNamingTheField) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(0.5));
  ControllerNode controller(lcm, robot, gradient_opts());
  Observer obs(lcm);
  obs.script = [&](const arm_state_t& s) {
    if (s.seq != 10) return;
    task::Objective negative = goal_objective(robot.model, in_plane(0.3, 0.0), 1, 0);
    negative.terms[0].weight = -1.0;
    obs.objective(negative, 0);
    arm_msgs::task_objective_t m;
    m.utime = 0;
    m.sender_id = kTool;
    m.seq = 1;
    planner::wire::objective_to_message(goal_objective(robot.model, in_plane(0.3, 0.0), 2, 0),
                                        "no_such_link", Eigen::Vector3d::Zero(), m);
    lcm.publish(std::string(kPrefix) + "/ARM_OBJECTIVE", &m);
    // num_terms claims 10^6 terms in a short buffer: refused before decode allocates.
    planner::wire::objective_to_message(goal_objective(robot.model, in_plane(0.3, 0.0), 3, 0), "",
                                        Eigen::Vector3d::Zero(), m);
    std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
    m.encode(b.data(), 0, static_cast<int>(b.size()));
    const std::size_t at = b.size() - m.terms[0]._getEncodedSizeNoHash() - 4;  // num_terms
    const std::uint8_t big[4] = {0x00, 0x0f, 0x42, 0x40};
    std::copy(big, big + 4, b.begin() + static_cast<long>(at));
    lcm.publish(std::string(kPrefix) + "/ARM_OBJECTIVE", b.data(), static_cast<unsigned>(b.size()));
  };
  ASSERT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  // The plant checks every objective too (its contact obstacles follow them) and refuses the
  // same three; the controller's refusals are those from its session.
  std::vector<refusal_t> mine;
  int from_plant = 0;
  for (const refusal_t& r : obs.refusals) {
    if (r.sender_id == kControllerSession) mine.push_back(r);
    if (r.sender_id == kPlantSession) ++from_plant;
  }
  EXPECT_EQ(from_plant, 3);
  ASSERT_EQ(mine.size(), 3U);
  EXPECT_EQ(mine[0].reason_code, refusal_t::REASON_OUT_OF_RANGE);
  EXPECT_NE(mine[0].reason.find("weight"), std::string::npos) << mine[0].reason;
  EXPECT_EQ(mine[1].reason_code, refusal_t::REASON_UNKNOWN_NAME);
  EXPECT_EQ(mine[1].field, "tool_link");
  EXPECT_EQ(mine[2].reason_code, refusal_t::REASON_DECODE_FAILED);
  EXPECT_NE(mine[2].reason.find("num_terms"), std::string::npos) << mine[2].reason;
  EXPECT_EQ(controller.counters().inputs_refused, 3);
  EXPECT_EQ(controller.counters().objectives_accepted, 0);
  EXPECT_EQ(obs.states.back().seq, 500);
}

// A goal beyond reach: the arm stretches towards it and the node publishes one stall event,
// classified as a singularity, with the objective it followed; while the arm stays there it
// re-sends the same event (same seq, same content) every second of state time.
TEST(ObjectiveMemq, AStallIsPublishedOnceWithItsClassificationAndReSentUnchanged) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(6.0));
  ControllerNode controller(lcm, robot, gradient_opts());
  Observer obs(lcm);
  obs.objective(goal_objective(robot.model, in_plane(0.8, 0.1), 3, 0), 0);
  ASSERT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(obs.stalls.size(), 1U);
  const auto& e = obs.stalls[0];
  EXPECT_EQ(e.reason_code, arm_msgs::stall_event_t::STALL_SINGULARITY) << e.reason;
  EXPECT_EQ(e.objective_id, 3);
  EXPECT_EQ(e.law_name, "gradient");
  EXPECT_LT(e.jacobian_sigma_min, 0.02);
  EXPECT_GT(e.goal_error, 0.2);
  EXPECT_GE(e.dwell_time, 0.2 - 1e-9);
  EXPECT_EQ(controller.counters().stalls_reported, 1);
  // The stall is declared within 6 s; re-sent at 1 s intervals until the run ends.
  ASSERT_GE(obs.stall_resends.size(), 1U);
  EXPECT_EQ(static_cast<std::int64_t>(obs.stall_resends.size()),
            controller.counters().stall_resends);
  for (const auto& again : obs.stall_resends) {
    EXPECT_EQ(again.state_seq, e.state_seq) << "the same event, not a new one";
    EXPECT_EQ(again.reason, e.reason);
  }
}

}  // namespace
}  // namespace arm::controller
