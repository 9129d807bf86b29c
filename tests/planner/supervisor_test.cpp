// The supervisor's decisions in-process (no bus): on the 2-link arm with the same objective the
// stall scenario uses (eq. 19 plus two inverse-square obstacles), a stall of the objective in
// force becomes a plan request from the stall to the goal; a successful plan hands over to
// tracking; the arm near the goal hands back; everything else is ignored with a reason.
#include "supervisor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <variant>

#include "arm/model/loaders.hpp"
#include "arm/planner/motion_planner.hpp"

namespace arm::planner {
namespace {

model::Model two_link() {
  return model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"}).model;
}

// Goal 0.42 m out along +y from the shoulder at (0, 0, 0.6) m, the tool point = the end effector.
task::Objective objective(const model::Model& m) {
  task::Objective o;
  o.id = 1;
  o.version = 0;
  o.goal_kind = task::GoalKind::kTaskPosition;
  o.goal_position = Eigen::Vector3d(0.0, 0.42, 0.6);
  o.tool = task::tool_point(m, "", Eigen::Vector3d::Zero());
  task::Term endpoint;
  endpoint.kind = task::TermKind::kEndpointQuadratic;
  endpoint.weight = 10.0;
  o.terms.push_back(endpoint);
  return o;
}

const Eigen::Vector2d kStallQ(0.2928, 2.5559);  // [rad] the tool 0.15 m out along +y

SupervisorOptions on() {
  SupervisorOptions o;
  o.enabled = true;
  o.time_limit = 2.0;
  return o;
}

StallReport stall_of(const task::Objective& o) {
  return {o.id, o.version, kStallQ, "local minimum"};
}

TEST(Supervisor, AStallOfTheObjectiveInForceAsksForAPlanFromTheStallToItsGoal) {
  const auto m = two_link();
  Supervisor sup(m, on());
  const task::Objective o = objective(m);
  const SupervisorDecision task = sup.on_task(o, kStallQ);
  EXPECT_EQ(task.event, SupervisorEvent::kTask);
  EXPECT_EQ(task.to, SupervisorMode::kGradient);
  EXPECT_TRUE(task.hands_over());
  // |y - y_d| = 0.42 - 0.15 at the stall (the stall q puts the tool 0.15 m out; 1 mm: the
  // configuration is given to 4 decimals)
  EXPECT_NEAR(task.goal_error, 0.27, 1e-3);
  auto asked = sup.on_stall(stall_of(o));
  ASSERT_TRUE(std::holds_alternative<PlanRequest>(asked));
  const auto& r = std::get<PlanRequest>(asked);
  EXPECT_EQ(r.planner, "RRTConnect");
  EXPECT_EQ(r.q_start, Eigen::VectorXd(kStallQ));
  EXPECT_EQ(r.goal_kind, task::GoalKind::kTaskPosition);
  EXPECT_EQ(r.goal_position, o.goal_position);
  EXPECT_DOUBLE_EQ(r.time_limit, 2.0);
  // The tool point the request names is the objective's (frame_point inverts tool_point).
  const task::ArmPoint back = task::tool_point(m, r.tool_link, r.tool_point);
  EXPECT_EQ(back.body, o.tool.body);
  EXPECT_LT((back.offset - o.tool.offset).norm(), 1e-12);
}

TEST(Supervisor, ASuccessfulPlanHandsOverToTrackingAndTheArmNearTheGoalHandsBack) {
  const auto m = two_link();
  Supervisor sup(m, on());
  const task::Objective o = objective(m);
  sup.on_task(o, kStallQ);
  auto asked = sup.on_stall(stall_of(o));
  ASSERT_TRUE(std::holds_alternative<PlanRequest>(asked));
  MotionPlanner motion(m);
  const PlanOutcome out = motion.plan(std::get<PlanRequest>(asked));
  ASSERT_EQ(out.result, PlanResult::kSuccess) << out.reason;
  const SupervisorDecision d = sup.on_plan(out, kStallQ);
  EXPECT_EQ(d.event, SupervisorEvent::kStallPlanned);
  EXPECT_EQ(d.to, SupervisorMode::kTracking);
  EXPECT_NE(d.reason.find("RRTConnect"), std::string::npos) << d.reason;
  // Far from the goal with time left: no hand-back; a second stall is ignored while tracking.
  EXPECT_FALSE(sup.on_state(kStallQ, 1.0).has_value());
  EXPECT_TRUE(std::holds_alternative<SupervisorDecision>(sup.on_stall(stall_of(o))));
  // At the trajectory's last knot the tool is on the goal (the IK goal: its tolerance is far
  // below the 2 cm hand-back distance).
  const auto back = sup.on_state(out.trajectory.back().q, 0.0);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->event, SupervisorEvent::kNearGoal);
  EXPECT_EQ(back->to, SupervisorMode::kGradient);
  EXPECT_LT(back->goal_error, 0.02);
  EXPECT_EQ(sup.mode(), SupervisorMode::kGradient);
}

TEST(Supervisor, AnEndedTrajectoryHandsBackAfterTheSettleTimeWhateverTheGoalError) {
  const auto m = two_link();
  Supervisor sup(m, on());
  const task::Objective o = objective(m);
  sup.on_task(o, kStallQ);
  MotionPlanner motion(m);
  const PlanOutcome out = motion.plan(std::get<PlanRequest>(sup.on_stall(stall_of(o))));
  ASSERT_EQ(out.result, PlanResult::kSuccess) << out.reason;
  sup.on_plan(out, kStallQ);
  EXPECT_FALSE(sup.on_state(kStallQ, -0.49).has_value()) << "settle_time is 0.5 s";
  const auto back = sup.on_state(kStallQ, -0.5);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->event, SupervisorEvent::kNearGoal);
  EXPECT_NE(back->reason.find("ended"), std::string::npos) << back->reason;
}

TEST(Supervisor, StallsOfOtherObjectivesOrOutsideGradientModeAreIgnoredWithTheReason) {
  const auto m = two_link();
  Supervisor sup(m, on());
  const task::Objective o = objective(m);
  auto idle = sup.on_stall(stall_of(o));
  ASSERT_TRUE(std::holds_alternative<SupervisorDecision>(idle));
  EXPECT_EQ(std::get<SupervisorDecision>(idle).event, SupervisorEvent::kStallIgnored);
  EXPECT_NE(std::get<SupervisorDecision>(idle).reason.find("idle"), std::string::npos);
  sup.on_task(o, kStallQ);
  StallReport other = stall_of(o);
  other.objective_version = 3;
  auto d = sup.on_stall(other);
  ASSERT_TRUE(std::holds_alternative<SupervisorDecision>(d));
  EXPECT_NE(std::get<SupervisorDecision>(d).reason.find("not of the supervised 1 v0"),
            std::string::npos)
      << std::get<SupervisorDecision>(d).reason;
  StallReport short_q = stall_of(o);
  short_q.q = Eigen::VectorXd::Zero(1);
  EXPECT_TRUE(std::holds_alternative<SupervisorDecision>(sup.on_stall(short_q)));
}

TEST(Supervisor, AFailedPlanKeepsTheGradientLawAndAttemptsAreBounded) {
  const auto m = two_link();
  SupervisorOptions opt = on();
  opt.max_attempts = 2;
  Supervisor sup(m, opt);
  task::Objective o = objective(m);
  o.goal_position = Eigen::Vector3d(0.0, 2.0, 0.6);  // 2 m out: beyond the 0.52 m reach
  sup.on_task(o, kStallQ);
  MotionPlanner motion(m);
  for (int attempt = 1; attempt <= 2; ++attempt) {
    auto asked = sup.on_stall(stall_of(o));
    ASSERT_TRUE(std::holds_alternative<PlanRequest>(asked)) << "attempt " << attempt;
    const PlanOutcome out = motion.plan(std::get<PlanRequest>(asked));
    EXPECT_EQ(out.result, PlanResult::kGoalUnreachable) << out.reason;
    const SupervisorDecision d = sup.on_plan(out, kStallQ);
    EXPECT_EQ(d.event, SupervisorEvent::kPlanFailed);
    EXPECT_EQ(d.to, SupervisorMode::kGradient);
    EXPECT_FALSE(d.hands_over());
    EXPECT_NE(d.reason.find("goal unreachable"), std::string::npos) << d.reason;
  }
  auto third = sup.on_stall(stall_of(o));
  ASSERT_TRUE(std::holds_alternative<SupervisorDecision>(third));
  EXPECT_NE(std::get<SupervisorDecision>(third).reason.find("max_attempts"), std::string::npos);
}

TEST(Supervisor, AnObjectiveWithoutAGoalIsNotSupervised) {
  const auto m = two_link();
  Supervisor sup(m, on());
  task::Objective o = objective(m);
  o.goal_kind = task::GoalKind::kNone;
  o.terms.front().kind = task::TermKind::kJointLimit;
  o.terms.front().params = {0.1, 1e-3};
  const SupervisorDecision d = sup.on_task(o, kStallQ);
  EXPECT_EQ(d.to, SupervisorMode::kIdle);
  EXPECT_TRUE(d.hands_over()) << "the gradient law still follows it, unsupervised";
  EXPECT_FALSE(sup.objective().has_value());
}

TEST(Supervisor, BadOptionsAreRefusedNamingTheOption) {
  const auto m = two_link();
  auto refused = [&](SupervisorOptions o, const std::string& what) {
    try {
      Supervisor s(m, o);
      ADD_FAILURE() << "accepted; expected a refusal naming " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  SupervisorOptions o = on();
  o.planner = "Dijkstra";
  refused(o, "'Dijkstra' is unknown");
  o = on();
  o.time_limit = 0.0;
  refused(o, "time_limit");
  o = on();
  o.handback_distance = std::nan("");
  refused(o, "handback_distance");
  o = on();
  o.settle_time = -1.0;
  refused(o, "settle_time");
  o = on();
  o.max_attempts = 0;
  refused(o, "max_attempts");
  o = on();
  o.tracking_hold = -0.1;
  refused(o, "tracking_hold");
  o = on();
  o.reselect_period = 0.0;
  refused(o, "reselect_period");
  o = on();
  o.reselects = -1;
  refused(o, "reselects");
}

}  // namespace
}  // namespace arm::planner

// The supervisor's hand-over trajectory: it rests where the plan starts for the hold, then
// follows the plan shifted by it; with no hold it is the plan itself. Either way its knot times
// rise strictly, as the controller requires of a reference (a rest knot at t = 0 before a plan
// knot at t = 0 would be refused).
TEST(Supervisor, HandOverTrajectoryRestsForTheHoldThenFollowsThePlan) {
  std::vector<arm::planner::TrajectoryKnot> plan(3);
  for (int k = 0; k < 3; ++k) {
    plan[k].t = 0.5 * k;
    plan[k].q = Eigen::Vector2d(0.1 * k, -0.2 * k);
    plan[k].qd = Eigen::Vector2d(1.0, 2.0);  // nonzero, so the rest knot's zeroing shows
    plan[k].qdd = Eigen::Vector2d(3.0, 4.0);
  }
  const auto held = arm::planner::rest_then_follow(plan, 0.3);
  ASSERT_EQ(held.size(), 4u);
  EXPECT_EQ(held[0].t, 0.0);
  EXPECT_EQ(held[0].q, plan[0].q);
  EXPECT_TRUE(held[0].qd.isZero() && held[0].qdd.isZero());
  for (std::size_t k = 0; k < plan.size(); ++k) {
    EXPECT_EQ(held[k + 1].t, plan[k].t + 0.3);
    EXPECT_EQ(held[k + 1].q, plan[k].q);
    EXPECT_EQ(held[k + 1].qd, plan[k].qd);
  }
  const auto direct = arm::planner::rest_then_follow(plan, 0.0);
  ASSERT_EQ(direct.size(), plan.size());
  for (std::size_t k = 0; k < plan.size(); ++k) EXPECT_EQ(direct[k].t, plan[k].t);
  for (const auto* t : {&held, &direct})
    for (std::size_t k = 1; k < t->size(); ++k) EXPECT_GT((*t)[k].t, (*t)[k - 1].t);
  EXPECT_TRUE(arm::planner::rest_then_follow({}, 0.3).empty());
}
