// Stall points of the gradient law (sec. 4.2.2) as events: the pure StallDetector's
// classification, then two closed loops on the 2-link arm that must stall with the right
// reason (a spurious local minimum of a summed objective; a goal beyond reach, which ends at the
// stretched-out singularity), and the navigation function on the same sphere world reaching the
// goal without a stall.
#include <gtest/gtest.h>

#include <cmath>

#include "../model/test_support.hpp"
#include "arm/controller/registry.hpp"
#include "arm/controller/stall_detector.hpp"
#include "arm/model/kinematics.hpp"
#include "closed_loop.hpp"
#include "objective_fixtures.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using testing::endpoint_objective;
using testing::rigid_plant_options;
using testing::sphere;

// ---------------------------------------------------------------------------------------------
// The detector alone, on hand-made evaluations.

struct Synthetic {
  model::RobotDescription robot = load_shipped("planar_2link");
  task::Objective objective = endpoint_objective(robot.model, Eigen::Vector3d(0, 0.3, 0.6), 1.0);
  task::ObjectiveData data{robot.model, objective};
  Synthetic() {
    data.tool_jacobian = Eigen::MatrixXd::Zero(3, 2);
    data.tool_jacobian(1, 0) = 0.5;
    data.tool_jacobian(2, 1) = 0.3;  // sigma_min 0.3 m/rad: regular
    data.gradient = Eigen::Vector2d::Zero();
    data.task_gradient = Eigen::Vector3d::Zero();
    data.goal_error = 0.2;
    data.value = 0.04;
  }
};

std::optional<StallEvent> feed(StallDetector& d, Synthetic& s, const Eigen::VectorXd& qd,
                               double from, double to, double dt = 1e-3) {
  std::optional<StallEvent> first;
  int events = 0;
  for (double t = from; t <= to + 1e-12; t += dt) {
    if (auto e = d.update(t, qd, s.data)) {
      ++events;
      if (!first) first = e;
    }
  }
  EXPECT_LE(events, 1) << "a stall is reported once";
  return first;
}

TEST(StallDetector, AtRestAtACriticalPointAwayFromTheGoalIsALocalMinimumAfterTheDwell) {
  Synthetic s;
  StallDetector d;  // dwell 0.2 s
  const Eigen::Vector2d still(1e-4, 0.0);
  EXPECT_FALSE(feed(d, s, still, 0.0, 0.19)) << "not before the dwell time";
  const auto e = feed(d, s, still, 0.191, 0.5);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->reason, StallReason::kLocalMinimum);
  EXPECT_NE(e->text.find("local minimum"), std::string::npos) << e->text;
  EXPECT_NEAR(e->dwell, 0.2, 1.5e-3);
  EXPECT_NEAR(e->sigma_min, 0.3, 1e-12);
}

TEST(StallDetector, ATaskGradientInTheKernelOfASingularJacobianIsASingularity) {
  Synthetic s;
  s.data.tool_jacobian(2, 1) = 1e-4;                  // rank 1: sigma_min 1e-4
  s.data.task_gradient = Eigen::Vector3d(0, 0, 2.0);  // pulls along the lost direction
  StallDetector d;
  const auto e = feed(d, s, Eigen::Vector2d::Zero(), 0.0, 0.5);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->reason, StallReason::kSingularity) << e->text;
}

TEST(StallDetector, AtRestWithALargeGradientIsNoProgress) {
  Synthetic s;
  s.data.gradient = Eigen::Vector2d(3.0, 0.0);  // the law pushes, something holds the arm
  StallDetector d;
  const auto e = feed(d, s, Eigen::Vector2d::Zero(), 0.0, 0.5);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->reason, StallReason::kNoProgress);
}

TEST(StallDetector, AtTheGoalOrMovingOrWithoutAGoalThereIsNoStall) {
  Synthetic s;
  StallDetector d;
  s.data.goal_error = 0.005;  // inside the 1 cm tolerance
  EXPECT_FALSE(feed(d, s, Eigen::Vector2d::Zero(), 0.0, 1.0));
  s.data.goal_error = 0.2;
  EXPECT_FALSE(feed(d, s, Eigen::Vector2d(0.1, 0.0), 1.0, 2.0)) << "moving";
  s.data.goal_error = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(feed(d, s, Eigen::Vector2d::Zero(), 2.0, 3.0)) << "no goal";
}

TEST(StallDetector, ReportsAgainOnlyAfterTheArmMovedOffOrAReset) {
  Synthetic s;
  StallDetector d;
  ASSERT_TRUE(feed(d, s, Eigen::Vector2d::Zero(), 0.0, 0.5));
  EXPECT_FALSE(feed(d, s, Eigen::Vector2d::Zero(), 0.501, 1.5)) << "same stall";
  EXPECT_FALSE(feed(d, s, Eigen::Vector2d(0.5, 0.0), 1.501, 1.6)) << "moves off";
  EXPECT_TRUE(feed(d, s, Eigen::Vector2d::Zero(), 1.601, 2.0)) << "a new stall";
  d.reset();
  EXPECT_TRUE(feed(d, s, Eigen::Vector2d::Zero(), 2.001, 2.5)) << "after a reset";
}

TEST(StallDetector, RefusesThresholdsThatAreNotPositive) {
  StallOptions o;
  o.dwell_time = 0.0;
  ASSERT_TRUE(stall_options_problem(o));
  EXPECT_NE(stall_options_problem(o)->find("dwell_time"), std::string::npos);
  EXPECT_FALSE(stall_options_problem(StallOptions{}));
}

TEST(StallDetector, SmallestSingularValueMatchesTheClosedForm) {
  Eigen::MatrixXd j(3, 2);
  j << 0, 0, 3, 0, 0, 4;  // singular values 4 and 3
  EXPECT_NEAR(smallest_singular_value(j), 3.0, 1e-12);
  Eigen::MatrixXd wide = Eigen::MatrixXd::Zero(3, 7);
  wide(0, 0) = 2.0;
  wide(1, 3) = 0.5;
  wide(2, 6) = 1.0;  // singular values 2, 1, 0.5
  EXPECT_NEAR(smallest_singular_value(wide), 0.5, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Closed loops on the 2-link arm. Its tool moves in the plane x = 0 about the shoulder at
// (0, 0, 0.6) m with reach 0.52 m (links of 0.26 m). Points below are (y, z) offsets from the
// shoulder.

Eigen::Vector3d in_plane(double y, double z) { return {0.0, y, 0.6 + z}; }

Eigen::Vector3d tool(const model::Model& m, const Eigen::VectorXd& q) {
  model::Data d(m);
  return model::end_effector_pose(m, d, q).translation();
}

// Configuration with the tool at `target` and the elbow bent `elbow` (sign) by a scan of q1 for
// the elbow angle of the law of cosines, refined by Gauss-Newton.
Eigen::VectorXd place_tool(const model::Model& m, const Eigen::Vector3d& target, double elbow) {
  const double r = (target - in_plane(0, 0)).norm(), l = 0.26;
  Eigen::VectorXd q(2);
  q[1] = elbow * std::acos(std::clamp((r * r - 2 * l * l) / (2 * l * l), -1.0, 1.0));
  double best = 1e9;
  for (int k = 0; k < 3600; ++k) {
    Eigen::VectorXd c = q;
    c[0] = -M_PI + k * (2 * M_PI / 3600);
    const double e = (tool(m, c) - target).norm();
    if (e < best) best = e, q[0] = c[0];
  }
  model::Data d(m);
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector3d e = target - model::end_effector_pose(m, d, q).translation();
    const Eigen::MatrixXd j = model::end_effector_jacobian(m, d, q).topRows(3);
    q += j.completeOrthogonalDecomposition().solve(e);
  }
  EXPECT_LT((tool(m, q) - target).norm(), 1e-9);
  return q;
}

struct GradientRun {
  std::vector<StallEvent> stalls;
  Eigen::VectorXd q_final;
  double max_rise = 0.0, v0 = 0.0;
};

// The gradient law with the detector fed once per cycle, as the node does.
GradientRun run_gradient(const model::RobotDescription& robot, const Eigen::VectorXd& q0,
                         std::shared_ptr<const task::Objective> objective, double duration,
                         const ParameterValues& gains) {
  auto law = default_registry().create("gradient");
  ControlContext c;
  c.model = robot.model;
  c.robot_model = robot.model;
  EXPECT_TRUE(law->configure(c, gains).ok);
  plant::Plant plant(robot, rigid_plant_options());
  plant.set_state(q0, Eigen::VectorXd::Zero(q0.size()));
  StallDetector detector;
  GradientRun out;
  Reference ref{q0, {}, {}, {}, objective};
  double lowest = std::numeric_limits<double>::infinity();
  const long steps = std::lround(duration / plant.dt());
  for (long k = 0; k <= steps; ++k) {
    const plant::Measurement& y = plant.measurement();
    const JointState s{plant.time(), y.q, y.qd};
    if (k == 0) law->activate(s, ref);
    const Eigen::VectorXd tau = law->compute(s, ref);
    if (auto e = detector.update(s.time, s.qd, *law->objective_evaluation()))
      out.stalls.push_back(*e);
    const double v = law->lyapunov(s, ref).value;
    if (k == 0) out.v0 = v;
    lowest = std::min(lowest, v);
    out.max_rise = std::max(out.max_rise, v - lowest);
    if (k < steps) plant.step({plant::InputMode::kTorque, tau});
  }
  out.q_final = plant.measurement().q;
  return out;
}

// The sphere world: the goal 0.42 m out along +y, two spheres of 5 cm at (0.30, +-0.06) leaving a
// 2 cm gap on the straight way to it, the start at 0.15 m; a sphere of 5 cm round the shoulder
// covers the folded singularity (tool at the shoulder, q2 = pi) so the world holds no singular
// configuration of the arm inside the workspace sphere (radius 0.5 m < the reach 0.52 m).
struct GapWorld {
  model::RobotDescription robot = load_shipped("planar_2link");
  Eigen::Vector3d goal = in_plane(0.42, 0.0);
  std::vector<task::Obstacle> obstacles = {sphere(1, in_plane(0.30, 0.06), 0.05),
                                           sphere(2, in_plane(0.30, -0.06), 0.05),
                                           sphere(3, in_plane(0.0, 0.0), 0.05)};
  Eigen::VectorXd q0 = place_tool(robot.model, in_plane(0.15, 0.0), 1.0);
};

// Goal attraction (eq. 19, 10 J/m^2) plus the inverse-square potential of the two gap spheres on
// the tool point (2e-3 J m^2): near the gap their pushes back add up to more than the pull, so
// the summed objective has a minimum in front of the gap, ~0.1 m short of the goal.
TEST(StallOnTheArm, ASummedObjectiveWithASpuriousMinimumStallsThereAsALocalMinimum) {
  GapWorld w;
  task::Objective o = endpoint_objective(w.robot.model, w.goal, 10.0);
  o.obstacles = w.obstacles;
  for (int id : {1, 2})
    o.terms.push_back({task::TermKind::kObstacleNewton,
                       task::Space::kTask,
                       "gap",
                       2e-3,
                       {static_cast<double>(id), 0.0, 0.0}});
  const GradientRun r =
      run_gradient(w.robot, w.q0, std::make_shared<const task::Objective>(o), 6.0, {{"kd", {0.5}}});
  ASSERT_EQ(r.stalls.size(), 1U);
  EXPECT_EQ(r.stalls[0].reason, StallReason::kLocalMinimum) << r.stalls[0].text;
  EXPECT_GT(r.stalls[0].goal_error, 0.05) << "stalled short of the goal";
  EXPECT_LE(r.max_rise, 1e-6 * r.v0);
  std::cout << "stall: " << r.stalls[0].text << "\n";
}

// The navigation function on the same world (kappa from check_navigation): the guarantee is
// claimed, and the arm reaches the goal (1 cm, the detector's goal tolerance) without a stall.
TEST(StallOnTheArm, TheNavigationFunctionOnTheSameWorldReachesTheGoal) {
  GapWorld w;
  task::Objective o = endpoint_objective(w.robot.model, w.goal, 1.0);
  o.obstacles = w.obstacles;
  o.terms.clear();
  o.terms.push_back(
      {task::TermKind::kNavigation, task::Space::kTask, "nav", 10.0, {2.0, 0.5, 0.0, 0.0, 0.6}});
  task::NavigationCheck check = task::check_navigation(o, w.robot.model);
  if (!check.guaranteed && std::isfinite(check.kappa_sufficient)) {
    o.terms[0].params[0] = check.kappa_sufficient;
    check = task::check_navigation(o, w.robot.model);
  }
  ASSERT_TRUE(check.guaranteed) << check.reason;
  const GradientRun r = run_gradient(w.robot, w.q0, std::make_shared<const task::Objective>(o),
                                     20.0, {{"kd", {0.5}}});
  EXPECT_TRUE(r.stalls.empty()) << r.stalls.front().text;
  EXPECT_LT((tool(w.robot.model, r.q_final) - w.goal).norm(), 1e-2);
  EXPECT_LE(r.max_rise, 1e-6 * r.v0);
  std::cout << "navigation function, kappa " << o.terms[0].params[0] << ": final error "
            << (tool(w.robot.model, r.q_final) - w.goal).norm() << " m\n";
}

// A goal 0.8 m out (the reach is 0.52 m): the arm stretches towards it and comes to rest with
// the task gradient along the arm, in ker Dg^T: a kinematic singularity.
TEST(StallOnTheArm, AGoalBeyondReachEndsAtTheStretchedSingularity) {
  const auto robot = load_shipped("planar_2link");
  auto o = std::make_shared<const task::Objective>(
      endpoint_objective(robot.model, in_plane(0.8, 0.1), 10.0));
  const GradientRun r = run_gradient(robot, Eigen::Vector2d(0.3, 0.8), o, 6.0, {{"kd", {0.5}}});
  ASSERT_EQ(r.stalls.size(), 1U);
  EXPECT_EQ(r.stalls[0].reason, StallReason::kSingularity) << r.stalls[0].text;
  EXPECT_LT(r.stalls[0].sigma_min, 0.02);
  std::cout << "stall: " << r.stalls[0].text << "\n";
}

}  // namespace
}  // namespace arm::controller
