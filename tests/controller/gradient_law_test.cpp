// The gradient law of sec. 4.2.2 (eqs. 21-22) on the plant library, in process: it brings the
// 2-link and the 7-DOF arm to task-space goals with V = eps~ + 1/2 q'^T M q' never rising; an
// inverse-square obstacle potential keeps a clearance that V(0) predicts; a changed objective
// redirects a moving arm without a torque jump.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../model/test_support.hpp"
#include "arm/controller/registry.hpp"
#include "arm/controller/stall_detector.hpp"
#include "arm/model/kinematics.hpp"
#include "closed_loop.hpp"
#include "objective_fixtures.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using model::testing::random_configuration;
using testing::endpoint_objective;
using testing::rigid_plant_options;
using testing::run_closed_loop;
using testing::sphere;
using testing::with_objective;

std::unique_ptr<ControlLaw> gradient_law(const model::RobotDescription& robot,
                                         const ParameterValues& gains) {
  auto law = default_registry().create("gradient");
  ControlContext c;
  c.model = robot.model;
  c.robot_model = robot.model;
  c.dt = rigid_plant_options().dt;
  const ConfigureResult r = law->configure(c, gains);
  EXPECT_TRUE(r.ok) << r.reason;
  return law;
}

Eigen::Vector3d tool_position(const model::Model& m, const Eigen::VectorXd& q) {
  model::Data d(m);
  return model::end_effector_pose(m, d, q).translation();
}

// A goal: the tool position of a random configuration whose position Jacobian has
// sigma_min >= 0.05 m/rad. Near a singular configuration the task stiffness the arm feels,
// Dg^T K Dg, vanishes with sigma_min^2 and convergence slows without bound (an honest property
// of the law, which the stall tests show at sigma_min = 0); these tests are about reaching goals.
Eigen::Vector3d regular_goal(const model::Model& m, std::mt19937& rng) {
  model::Data d(m);
  for (;;) {
    const Eigen::VectorXd q = random_configuration(m, rng);
    const Eigen::MatrixXd j = model::end_effector_jacobian(m, d, q).topRows(3);
    if (smallest_singular_value(j) >= 0.05) return model::end_effector_pose(m, d, q).translation();
  }
}

// Tolerances. V may rise by rounding only: the plant is the rigid arm of eq. 15 stepped by
// semi-implicit Euler at 1 ms, whose energy error does not accumulate and, with the law's damping
// K2, is dominated by the dissipation -q'^T K2 q' dt per step (the conformance suite measures
// rises of 0 for the certified laws). 1e-6 V(0) is the rounding margin used there.
constexpr double kRiseTolerance = 1e-6;

// The 2-link arm in its vertical plane (y-z) from 10 random starts to 10 reachable, regular goals:
// within 1 mm after 10 s. eps = 50 |y - y_d|^2 J (a task stiffness of 100 N/m), K2 = 1 N m s/rad:
// joint stiffness ~ 100 N/m x sigma^2 >= 100 x 0.05^2 = 0.25 N m/rad in the weakest direction,
// so 10 s is >= 2.5 time constants K2 / k there and many more in the others (measured: every
// trial within 1 mm); 1 mm is 0.2 % of the reach and well above the integrator's resolution.
TEST(GradientLaw, BringsThePlanarArmToTaskGoalsFromRandomStartsWithVNeverRising) {
  const auto robot = load_shipped("planar_2link");
  std::mt19937 rng(4202);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q0 = random_configuration(robot.model, rng);
    const Eigen::Vector3d goal = regular_goal(robot.model, rng);
    auto objective =
        std::make_shared<const task::Objective>(endpoint_objective(robot.model, goal, 50.0));
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(q0, Eigen::VectorXd::Zero(2));
    auto law = gradient_law(robot, {{"kd", {1.0}}});
    const auto trace = run_closed_loop(plant, *law, with_objective(q0, objective), 10.0);
    const double v0 = trace.lyapunov.front().value;
    EXPECT_TRUE(trace.always_certified()) << trace.lyapunov.back().reason;
    EXPECT_LE(trace.max_rise_of_v(), kRiseTolerance * v0) << "trial " << trial;
    const double error = (tool_position(robot.model, trace.q.back()) - goal).norm();
    EXPECT_LT(error, 1e-3) << "trial " << trial << " from " << q0.transpose() << " speed "
                           << trace.qd.back().norm();
  }
}

// The 7-DOF Panda from 10 random starts (inside its joint ranges) to 10 regular goals: within
// 2 mm after 10 s. eps = 100 |y - y_d|^2, K2 = 5 N m s/rad on the
// big joints, 1 on the wrist: the redundant directions only damp, which V allows (it bounds
// eps~ + kinetic energy, not the posture). 2 mm: 0.2 % of the reach.
TEST(GradientLaw, BringsThePandaToTaskGoalsFromRandomStartsWithVNeverRising) {
  const auto robot = load_shipped("panda");
  std::mt19937 rng(777);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q0 = random_configuration(robot.model, rng);
    const Eigen::Vector3d goal = regular_goal(robot.model, rng);
    auto objective =
        std::make_shared<const task::Objective>(endpoint_objective(robot.model, goal, 100.0));
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(q0, Eigen::VectorXd::Zero(7));
    auto law = gradient_law(robot, {{"kd", {5, 5, 5, 5, 1, 1, 1}}});
    const auto trace = run_closed_loop(plant, *law, with_objective(q0, objective), 10.0);
    const double v0 = trace.lyapunov.front().value;
    EXPECT_TRUE(trace.always_certified()) << trace.lyapunov.back().reason;
    EXPECT_LE(trace.max_rise_of_v(), kRiseTolerance * v0) << "trial " << trial;
    const double error = (tool_position(robot.model, trace.q.back()) - goal).norm();
    EXPECT_LT(error, 2e-3) << "trial " << trial << " goal " << goal.transpose() << " speed "
                           << trace.qd.back().norm() << " q " << trace.q.back().transpose();
  }
}

// Start/goal pairs on the Panda around a sphere of 0.1 m that admit a path: start and goal
// configurations whose every control sphere is at least 5 cm from the obstacle, goal tool point
// 20 cm from it.
struct Pair {
  Eigen::VectorXd q0;
  Eigen::Vector3d goal;
};
std::vector<Pair> free_pairs(const model::Model& m, const task::Obstacle& obstacle, int count,
                             std::uint32_t seed) {
  std::mt19937 rng(seed);
  task::Objective probe = endpoint_objective(m, Eigen::Vector3d::Zero(), 1.0);
  probe.obstacles.push_back(obstacle);
  probe.terms.push_back(
      {task::TermKind::kObstacleFiras, task::Space::kTask, "probe", 0.0, {1.0, 0.1, 0.01, 1.0}});
  task::ObjectiveData data(m, probe);
  std::vector<Pair> out;
  while (static_cast<int>(out.size()) < count) {
    const Eigen::VectorXd q0 = random_configuration(m, rng);
    const Eigen::VectorXd qg = random_configuration(m, rng);
    task::evaluate(m, probe, data, q0);
    if (data.clearance < 0.05) continue;
    task::evaluate(m, probe, data, qg);
    if (data.clearance < 0.05) continue;
    const Eigen::Vector3d goal = tool_position(m, qg);
    if ((goal - obstacle.pose.translation()).norm() < 0.3) continue;
    out.push_back({q0, goal});
  }
  return out;
}

double min_clearance(const model::Model& m, const task::Objective& o,
                     const std::vector<Eigen::VectorXd>& path) {
  task::ObjectiveData data(m, o);
  double c = std::numeric_limits<double>::infinity();
  for (const auto& q : path) {
    task::evaluate(m, o, data, q);
    c = std::min(c, data.clearance);
  }
  return c;
}

// The claim: with the inverse-square potential of sec. 4.1.1 on every control point of
// the arm (the spheres that cover its link shapes: ObjectiveData::clearance is their distance
// to the obstacle surface, a lower bound on the links'), no link comes closer to the obstacle
// than a stated clearance, on 50 random start/goal pairs that admit a path. Stated clearance:
// 1 cm. The potential is bounded (w / a^2 at the centroid), so this is a property of the weights
// chosen (w = 0.05 J m^2 against the goal's 20 J/m^2: near contact, 2 w / d^3 ~ 25 N against
// the goal's pull of ~ 20 N), not a theorem; the FIRAS test below is the provable one.
// Each pair runs 4 s (the arm has settled, |q'| small, well before).
TEST(GradientLaw, InverseSquareObstaclePotentialKeepsEveryLinkClearOnFiftyPairs) {
  const auto robot = load_shipped("panda");
  const model::Model& m = robot.model;
  const task::Obstacle ball = sphere(1, Eigen::Vector3d(0.45, 0.0, 0.45), 0.1);
  const double stated = 0.01;
  double worst = std::numeric_limits<double>::infinity();
  for (const Pair& pair : free_pairs(m, ball, 50, 2027)) {
    task::Objective o = endpoint_objective(m, pair.goal, 20.0);
    o.obstacles.push_back(ball);
    o.terms.push_back(
        {task::TermKind::kObstacleNewton, task::Space::kTask, "avoid", 0.05, {1.0, 0.0, 1.0}});
    auto objective = std::make_shared<const task::Objective>(o);
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(pair.q0, Eigen::VectorXd::Zero(7));
    auto law = gradient_law(robot, {{"kd", {5, 5, 5, 5, 1, 1, 1}}});
    const auto trace = run_closed_loop(plant, *law, with_objective(pair.q0, objective), 4.0);
    EXPECT_LE(trace.max_rise_of_v(), kRiseTolerance * trace.lyapunov.front().value);
    const double c = min_clearance(m, o, trace.q);
    EXPECT_GE(c, stated) << "start " << pair.q0.transpose();
    worst = std::min(worst, c);
  }
  RecordProperty("smallest_clearance_m", std::to_string(worst));
  std::cout << "inverse-square potential: smallest clearance over 50 pairs " << worst << " m\n";
}

// Khatib's potential (influence distance rho0) gives a clearance the Lyapunov function proves:
// every term is >= 0 and eps~(q(t)) <= V(t) <= V(0), so for every control sphere
//   w/2 (1/rho - 1/rho0)^2 <= V(0)   =>   rho >= 1 / (1/rho0 + sqrt(2 V(0) / w))
// (while rho >= rho_min, where the term saturates; the bound is only used when it exceeds
// rho_min). On 50 pairs the measured clearance stays above the bound less 1e-9 m (V may rise
// by rounding only, 1e-6 V(0), which moves the bound by ~1e-7 of itself).
TEST(GradientLaw, FirasPotentialKeepsTheClearanceVZeroPredicts) {
  const auto robot = load_shipped("panda");
  const model::Model& m = robot.model;
  const task::Obstacle ball = sphere(1, Eigen::Vector3d(0.45, 0.0, 0.45), 0.1);
  const double w = 0.05, rho0 = 0.15, rho_min = 0.002;
  double worst_margin = std::numeric_limits<double>::infinity();
  for (const Pair& pair : free_pairs(m, ball, 50, 2028)) {
    task::Objective o = endpoint_objective(m, pair.goal, 20.0);
    o.obstacles.push_back(ball);
    o.terms.push_back({task::TermKind::kObstacleFiras,
                       task::Space::kTask,
                       "avoid",
                       w,
                       {1.0, rho0, rho_min, 1.0}});
    auto objective = std::make_shared<const task::Objective>(o);
    task::ObjectiveData data(m, *objective);
    const double v0 = task::evaluate(m, *objective, data, pair.q0);  // at rest
    const double bound = 1.0 / (1.0 / rho0 + std::sqrt(2.0 * v0 * (1.0 + kRiseTolerance) / w));
    ASSERT_GT(bound, rho_min);
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(pair.q0, Eigen::VectorXd::Zero(7));
    auto law = gradient_law(robot, {{"kd", {5, 5, 5, 5, 1, 1, 1}}});
    const auto trace = run_closed_loop(plant, *law, with_objective(pair.q0, objective), 4.0);
    EXPECT_LE(trace.max_rise_of_v(), kRiseTolerance * v0);
    const double c = min_clearance(m, o, trace.q);
    EXPECT_GE(c, bound - 1e-9) << "start " << pair.q0.transpose();
    worst_margin = std::min(worst_margin, c - bound);
  }
  RecordProperty("smallest_clearance_minus_bound_m", std::to_string(worst_margin));
  std::cout << "FIRAS potential: smallest clearance - Lyapunov bound over 50 pairs " << worst_margin
            << " m\n";
}

// A new objective while the arm moves: with blend_time = 0 the torque jumps by the change of the
// gradient (here > 10 N m, the node's default swap bound); with the default blend (0.2 s) the
// largest change of the command between two cycles stays below 1 N m (the bound's tenth; the
// motion itself changes the command by ~0.1 N m per cycle), and the arm reaches the new goal.
TEST(GradientLaw, ANewObjectiveRedirectsTheMovingArmWithoutATorqueJump) {
  const auto robot = load_shipped("panda");
  const model::Model& m = robot.model;
  const Eigen::VectorXd q0 =
      (Eigen::VectorXd(7) << 0, -0.785, 0, -2.356, 0, 1.571, 0.785).finished();
  const Eigen::Vector3d first(0.5, 0.3, 0.4), second(0.4, -0.3, 0.6);
  auto a = std::make_shared<const task::Objective>(endpoint_objective(m, first, 100.0, 1));
  auto b = std::make_shared<const task::Objective>(endpoint_objective(m, second, 100.0, 2));
  auto redirect = [&](double t) {
    Reference r = with_objective(q0, t < 1.0 ? a : b)(t);
    return r;
  };
  for (const double blend : {0.0, 0.2}) {
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(q0, Eigen::VectorXd::Zero(7));
    auto law = gradient_law(robot, {{"kd", {5, 5, 5, 5, 1, 1, 1}}, {"blend_time", {blend}}});
    const auto trace = run_closed_loop(plant, *law, redirect, 5.0);
    double jump = 0.0;
    for (std::size_t k = 1; k < trace.tau.size(); ++k)
      jump = std::max(jump, (trace.tau[k] - trace.tau[k - 1]).cwiseAbs().maxCoeff());
    ASSERT_GT(trace.qd[1000].norm(), 0.05) << "the arm should be moving at the change";
    if (blend == 0.0) {
      EXPECT_GT(jump, 10.0) << "without a blend the gradient's change is a torque step";
    } else {
      EXPECT_LT(jump, 1.0);
      EXPECT_LT((tool_position(m, trace.q.back()) - second).norm(), 2e-3);
      // Not certified while blending, certified (and V non-increasing) after it.
      EXPECT_FALSE(trace.lyapunov[1100].certified);
      EXPECT_FALSE(trace.lyapunov[1100].reason.empty());
      EXPECT_TRUE(trace.lyapunov[1300].certified) << trace.lyapunov[1300].reason;
    }
    RecordProperty(blend == 0.0 ? "jump_without_blend" : "jump_with_blend", std::to_string(jump));
  }
}

// Without an objective the law only damps, and says so instead of claiming a certificate.
TEST(GradientLaw, WithoutAnObjectiveItOnlyDampsAndClaimsNoCertificate) {
  const auto robot = load_shipped("planar_2link");
  auto law = gradient_law(robot, {});
  const JointState s{0.0, Eigen::Vector2d(0.3, 0.2), Eigen::Vector2d(0.5, -0.5)};
  const Reference r{s.q, {}, {}, {}, {}};
  law->activate(s, r);
  (void)law->compute(s, r);
  const LyapunovReport v = law->lyapunov(s, r);
  EXPECT_FALSE(v.certified);
  EXPECT_NE(v.reason.find("no task objective"), std::string::npos) << v.reason;
  EXPECT_EQ(law->objective_evaluation(), nullptr);
}

}  // namespace
}  // namespace arm::controller
