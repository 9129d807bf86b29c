// The adaptive laws in closed loop with the in-process rigid-body plant
// (rigid_plant_options: Koditschek (1987)'s eq. 15, 1 kHz, zero-order hold).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>

#include "../model/test_support.hpp"
#include "adaptive_fixtures.hpp"
#include "arm/controller/law_switch.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using testing::rigid_plant_options;
using testing::run_adaptive;

ControlContext context_with(const model::Model& controller, const model::Model& robot) {
  ControlContext c;
  c.model = controller;
  c.robot_model = robot;
  c.dt = rigid_plant_options().dt;
  return c;
}

double max_abs_error(const testing::Trace& tr, double from, double to) {
  double m = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.t[k] >= from && tr.t[k] <= to) m = std::max(m, tr.error[k].cwiseAbs().maxCoeff());
  }
  return m;
}

double max_abs_torque(const testing::Trace& tr) {
  double m = 0.0;
  for (const auto& tau : tr.tau) m = std::max(m, tau.cwiseAbs().maxCoeff());
  return m;
}

// ---------------------------------------------------------------------------------------------
// MRAC, Koditschek (1987), sec. 2.3.4

struct MracRun {
  double early = 0.0, late = 0.0, rise = 0.0, v0 = 0.0;
};
MracRun run_mrac(double m_factor, double gamma, double duration) {
  const model::RobotDescription robot = load_shipped("pendulum_1dof");
  const model::Model guess = testing::with_body_scaled(robot.model, 0, m_factor);
  const auto law = default_registry().create("mrac_1dof");
  const ConfigureResult r = law->configure(context_with(guess, robot.model), {{"gamma", {gamma}}});
  EXPECT_TRUE(r.ok) << r.reason;
  plant::Plant plant(robot, rigid_plant_options());
  plant.set_state(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
  const auto ref = testing::sines(Eigen::VectorXd::Zero(1), {0.3, 0.15}, {2.0, 5.0});
  const testing::AdaptiveTrace tr = run_adaptive(plant, *law, ref, duration);
  MracRun out;
  out.early = max_abs_error(tr.loop, 0.0, 5.0);
  out.late = max_abs_error(tr.loop, duration - 5.0, duration);
  out.rise = tr.loop.max_rise_of_v();
  out.v0 = tr.loop.lyapunov.front().value;
  // Certified with a known truth and adaptation; with gamma = 0 and a wrong M it must say why not.
  EXPECT_EQ(tr.loop.always_certified(), gamma > 0.0) << tr.loop.lyapunov.front().reason;
  return out;
}

// The tracking error of a two-sine reference (0.3 rad at 2 rad/s plus 0.15 rad at 5 rad/s) goes
// to zero with the controller's M wrong by a factor of 5 either way, with the law's defaults
// (k1 = 4, k2 = 3, gamma = 50). Tolerances, over 150 s: the late error (last 5 s) must be below
// 2 % of the early error (first 5 s; measured 1.0 % with M-hat = M/5, 0.35 % with 5 M) and below
// 5e-3 rad (measured 3.2e-3 and 5.1e-4 rad: the floor of ~5e-4 rad is the reference model's own
// Euler discretisation at 1 kHz, x_m lagging q_d by O(dt)); the same wrong M without adaptation
// (gamma = 0) keeps a late error at least 10 times larger (measured 0.40 and 0.34 rad), so the
// convergence is the adaptation's. V, Koditschek (1987)'s extended Lyapunov function with the true
// M, must not rise by more than 2e-2 V(0) (measured 0 and 6.6e-3): V' = -e^T Q e holds in
// continuous time; the sampled loop (zero-order hold, Euler steps of k-hat) departs from it by
// O(dt) per step where V' is near zero.
TEST(MracOneDof, TrackingErrorVanishesWithInertiaWrongByFactorFive) {
  for (const double factor : {0.2, 5.0}) {
    const MracRun adaptive = run_mrac(factor, 50.0, 150.0);
    const MracRun fixed = run_mrac(factor, 0.0, 150.0);
    std::cout << "M-hat = " << factor << " M: early " << adaptive.early << " late " << adaptive.late
              << " rad; without adaptation late " << fixed.late << " rad; V rise " << adaptive.rise
              << " of V0 " << adaptive.v0 << "\n";
    EXPECT_LT(adaptive.late, 0.02 * adaptive.early) << factor;
    EXPECT_LT(adaptive.late, 5e-3) << factor;
    EXPECT_GT(fixed.late, 10.0 * adaptive.late) << factor;
    EXPECT_LE(adaptive.rise, 2e-2 * adaptive.v0) << factor;
  }
}

// ---------------------------------------------------------------------------------------------
// Slotine-Li on the Panda

// A payload of 2 kg, 0.1 m along the flange axis, on the last link; the controller's model
// carries half of it (a 50 % payload error). The reference moves every joint by two sines (0.3 rad
// at ~1.1 rad/s, 0.1 rad at ~2.9 rad/s) from rest on the reference; lambda = 5, K_D = [20 x 4,
// 3, 3, 1] (the hot-swap scenario's Panda damping), gamma = 1 (the default). Tolerances, 10 s:
//  - tracking: the error over the last 2 s is below half that of the first 2 s (measured 0.29)
//    and below a tenth of the same law's without adaptation (measured 0.048: 4.1e-3 rad against
//    8.5e-2 rad), so the convergence is the adaptation's;
//  - bounded estimates: p~^T Gamma^-1 p~ <= 2 V(0) (the bound V' <= 0 gives, with V(0) all in the
//    parameter term as s(0) = 0) at every sample, to 1e-6 relative (measured: attained at t = 0);
//  - V never rises by more than 1e-6 V(0) (measured 0: the estimate is updated before the command,
//    the semi-implicit order).
TEST(SlotineLi, PandaWithHalfThePayloadTracksWithBoundedEstimates) {
  model::RobotDescription robot = load_shipped("panda");
  const int last = robot.model.dof() - 1;
  const model::Model nominal = robot.model;
  robot.model = testing::with_point_mass(nominal, last, 2.0, Eigen::Vector3d(0.0, 0.0, 0.1));
  const model::Model guess =
      testing::with_point_mass(nominal, last, 1.0, Eigen::Vector3d(0.0, 0.0, 0.1));
  const Eigen::VectorXd q0 = (Eigen::VectorXd(7) << 0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8).finished();
  const auto ref = testing::sines(q0, {0.3, 0.1}, {1.1, 2.9});
  const auto run = [&](double gamma) {
    const auto law = default_registry().create("slotine_li");
    const ConfigureResult r = law->configure(
        context_with(guess, robot.model),
        {{"gamma", {gamma}}, {"kd", {20.0, 20.0, 20.0, 20.0, 3.0, 3.0, 1.0}}, {"lambda", {5.0}}});
    EXPECT_TRUE(r.ok) << r.reason;
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(ref(0.0).q, ref(0.0).qd);
    return run_adaptive(plant, *law, ref, 10.0);
  };
  const double gamma = 1.0;  // the law's default
  const testing::AdaptiveTrace adaptive = run(gamma);
  const testing::AdaptiveTrace fixed = run(0.0);
  const double early = max_abs_error(adaptive.loop, 0.0, 2.0);
  const double late = max_abs_error(adaptive.loop, 8.0, 10.0);
  const double late_fixed = max_abs_error(fixed.loop, 8.0, 10.0);
  const double v0 = adaptive.loop.lyapunov.front().value;
  // The Lyapunov bound on the estimate: p~^T Gamma^-1 p~ <= 2 V(0) at every time.
  const Eigen::VectorXd g = testing::documented_gamma(model::parameters(guess), gamma);
  const Eigen::VectorXd p = model::parameters(robot.model);
  double worst_err = 0.0, worst_weighted = 0.0;
  for (const auto& e : adaptive.estimate) {
    worst_err = std::max(worst_err, *e.error_norm);
    worst_weighted = std::max(worst_weighted, (e.estimate - p).cwiseAbs2().cwiseQuotient(g).sum());
  }
  const double rise = adaptive.loop.max_rise_of_v();
  std::cout << "slotine_li panda: early " << early << " late " << late << " rad, fixed late "
            << late_fixed << "; V0 " << v0 << " rise " << rise << "; |p~| start "
            << *adaptive.estimate.front().error_norm << " max " << worst_err << " end "
            << *adaptive.estimate.back().error_norm << "; max p~'G^-1 p~ / 2 V0 "
            << worst_weighted / (2.0 * v0) << "\n";
  EXPECT_TRUE(adaptive.loop.always_certified()) << adaptive.loop.lyapunov.front().reason;
  EXPECT_LT(late, 0.5 * early);
  EXPECT_LT(late, 0.1 * late_fixed);
  EXPECT_LE(worst_weighted, 2.0 * v0 * (1.0 + 1e-6));
  EXPECT_LE(rise, 1e-6 * v0);
}

// ---------------------------------------------------------------------------------------------
// Tomei's adaptive PD

// The 2-link arm in the vertical plane with its gravity parameters unknown: the controller's
// model has link 1 at 30 % and link 2 at 200 % of their masses and moments; the law's defaults
// (K_P = 10, K_D = 2, gamma = 2, epsilon = 2), from rest at q = 0 to q_d = (0.6, 0.4). Tolerances:
// the error after 24 s is below 1e-4 rad (measured 3.7e-8 rad); the same law without adaptation
// (gamma = 0: a PD with the wrong gravity) stays more than 0.02 rad away (measured 0.094 rad), so
// the test fails if adaptation does not do the work; the law is certified at every sample (V >= 0,
// V' <= 0 under the robot's model) and V never rises by more than 1e-9 V(0) (rounding; measured
// 9e-16).
TEST(TomeiAdaptivePd, ReachesTheSetPointWithUnknownGravityParameters) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  const model::Model guess =
      testing::with_body_scaled(testing::with_body_scaled(robot.model, 0, 0.3), 1, 2.0);
  const Eigen::Vector2d q_d(0.6, 0.4);
  const auto run = [&](double gamma) {
    const auto law = default_registry().create("tomei_adaptive_pd");
    const ConfigureResult r =
        gamma < 0.0 ? law->configure(context_with(guess, robot.model), {})
                    : law->configure(context_with(guess, robot.model), {{"gamma", {gamma}}});
    EXPECT_TRUE(r.ok) << r.reason;
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
    return run_adaptive(plant, *law, testing::set_point(q_d), 25.0);
  };
  const testing::AdaptiveTrace adaptive = run(-1.0);  // the law's defaults
  const testing::AdaptiveTrace fixed = run(0.0);
  const double final_error = max_abs_error(adaptive.loop, 24.0, 25.0);
  const double fixed_error = max_abs_error(fixed.loop, 24.0, 25.0);
  std::cout << "tomei: final error " << final_error << " rad (without adaptation " << fixed_error
            << "), |p~| " << *adaptive.estimate.front().error_norm << " -> "
            << *adaptive.estimate.back().error_norm << ", V rise " << adaptive.loop.max_rise_of_v()
            << " of V0 " << adaptive.loop.lyapunov.front().value << ", certified "
            << adaptive.loop.always_certified() << "\n";
  EXPECT_LT(final_error, 1e-4);
  EXPECT_GT(fixed_error, 0.02);
  EXPECT_TRUE(adaptive.loop.always_certified()) << adaptive.loop.lyapunov.back().reason;
  EXPECT_LE(adaptive.loop.max_rise_of_v(), 1e-9 * adaptive.loop.lyapunov.front().value);
}

// ---------------------------------------------------------------------------------------------
// Adaptive computed torque and its guard

// The controller's model has link 2 as a body without mass or inertia (an idealised zero body,
// as published tables have): M-hat(q) is singular from the first cycle (checked below), so
// M-hat^-1 in the adaptive law would be infinite. The guard raises the eigenvalues of M-hat to
// the floor; the test requires every command finite, the guard to have acted at the first
// cycle, and the command over 3 s of tracking within 2x the largest torque the arm itself needs
// on the reference (its inverse dynamics along q_r: 4.4 N m, mostly gravity; measured 4.0 and
// 5.5 N m, 0.91x and 1.23x). An unguarded inverse gives Inf; the guard's floor 1e-4 kg m^2 only
// keeps M_g^-1 <= 1e4, so a command near the arm's own needs is what the estimate and the
// feedback achieve, not the floor.
TEST(AdaptiveComputedTorque, GuardKeepsCommandsFiniteWithASingularInitialEstimate) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  const model::Model guess = testing::with_body_scaled(robot.model, 1, 0.0);
  model::Data d(guess);
  const Eigen::Vector2d q0(0.1, 0.2);
  const double smallest =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(model::mass_matrix(guess, d, q0))
          .eigenvalues()
          .minCoeff();
  ASSERT_LT(smallest, 1e-12) << "the initial M-hat should be singular";
  const auto ref = testing::sines(q0, {0.3}, {1.5});
  double needed = 0.0;  // max |tau| of the robot's inverse dynamics along the reference [N m]
  model::Data dr(robot.model);
  for (double t = 0.0; t <= 3.0; t += 1e-3) {
    const Reference r = ref(t);
    needed = std::max(
        needed, model::inverse_dynamics(robot.model, dr, r.q, r.qd, r.qdd).cwiseAbs().maxCoeff());
  }
  for (const char* name : {"adaptive_computed_torque", "craig_hsu_sastry"}) {
    const auto law = default_registry().create(name);
    ASSERT_TRUE(law->configure(context_with(guess, robot.model), {{"gamma", {0.05}}}).ok);
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(q0, Eigen::Vector2d::Zero());
    const testing::AdaptiveTrace tr = run_adaptive(plant, *law, ref, 3.0);
    bool finite = true;
    for (const auto& tau : tr.loop.tau) finite = finite && tau.allFinite();
    std::cout << name << ": max |tau| " << max_abs_torque(tr.loop) << " N m, interventions "
              << tr.estimate.back().interventions << ", final error "
              << max_abs_error(tr.loop, 2.0, 3.0) << " rad; the arm needs " << needed << " N m\n";
    EXPECT_TRUE(finite) << name;
    EXPECT_GE(tr.estimate.front().interventions, 1) << name << ": the guard did not act";
    EXPECT_LT(max_abs_torque(tr.loop), 2.0 * needed) << name;
  }
}

// ---------------------------------------------------------------------------------------------
// The estimate accessor and the hot-swap path

// parameter_estimate(): none before activate(); after it the controller's model's parameters,
// the robot's as truth and their distance over the adapted entries; activate() again resets a
// moved estimate. Non-adaptive laws have none.
TEST(AdaptiveLaws, EstimateIsExposedAndResetByActivate) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  const model::Model guess = testing::with_body_scaled(robot.model, 1, 0.5);
  const Eigen::VectorXd p0 = model::parameters(guess);
  const Eigen::VectorXd p = model::parameters(robot.model);
  const Eigen::Vector2d q_d(0.5, 0.2);
  const JointState start{0.0, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.3, -0.2)};
  const Reference ref{q_d, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), {}, {}};
  for (const char* name : {"adaptive_gravity_pd", "adaptive_computed_torque", "craig_hsu_sastry",
                           "slotine_li", "tomei_adaptive_pd"}) {
    const auto law = default_registry().create(name);
    ASSERT_TRUE(law->configure(context_with(guess, robot.model), {}).ok) << name;
    EXPECT_FALSE(law->parameter_estimate().has_value()) << name;
    law->activate(start, ref);
    const auto e0 = law->parameter_estimate();
    ASSERT_TRUE(e0.has_value()) << name;
    EXPECT_EQ(e0->estimate, p0) << name;
    ASSERT_TRUE(e0->truth.has_value());
    EXPECT_EQ(*e0->truth, p) << name;
    ASSERT_EQ(e0->names.size(), static_cast<std::size_t>(p.size()));
    EXPECT_EQ(e0->names[10], robot.model.bodies[1].name + ".m");
    double expected = 0.0;
    for (Eigen::Index i = 0; i < p.size(); ++i) {
      if (e0->adapted[static_cast<std::size_t>(i)]) expected += std::pow(p0[i] - p[i], 2);
    }
    EXPECT_NEAR(*e0->error_norm, std::sqrt(expected), 1e-12) << name;
    for (int k = 0; k < 10; ++k) (void)law->compute(start, ref);
    EXPECT_NE(law->parameter_estimate()->estimate, p0) << name << ": the estimate did not move";
    law->activate(start, ref);
    EXPECT_EQ(law->parameter_estimate()->estimate, p0) << name << ": activate() did not reset";
  }
  const auto mrac = default_registry().create("mrac_1dof");
  const model::RobotDescription pendulum = load_shipped("pendulum_1dof");
  ASSERT_TRUE(mrac->configure(context_with(pendulum.model, pendulum.model), {}).ok);
  mrac->activate({0.0, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)},
                 {Eigen::VectorXd::Constant(1, 0.3), {}, {}, {}, {}});
  const auto k = mrac->parameter_estimate();
  ASSERT_TRUE(k.has_value());
  EXPECT_NEAR(*k->error_norm, 0.0, 1e-15);
  EXPECT_EQ(k->names, (std::vector<std::string>{"alpha", "beta", "gamma"}));
  const auto pd = default_registry().create("pd_gravity");
  ASSERT_TRUE(pd->configure(context_with(robot.model, robot.model), {}).ok);
  pd->activate(start, ref);
  EXPECT_FALSE(pd->parameter_estimate().has_value());
}

// The law switch takes an adaptive law over from a running one (the controller node's hot-swap
// path) and a second request for it starts a fresh estimate: each swap runs activate().
TEST(AdaptiveLaws, HotSwapStartsAFreshEstimate) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  const model::Model guess = testing::with_body_scaled(robot.model, 1, 0.5);
  LawSwitch sw(default_registry(), context_with(guess, robot.model),
               std::numeric_limits<double>::infinity());
  plant::Plant plant(robot, rigid_plant_options());
  plant.set_state(Eigen::Vector2d(0.1, 0.1), Eigen::Vector2d::Zero());
  const Reference ref{
      Eigen::Vector2d(0.5, 0.2), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), {}, {}};
  const auto state = [&] {
    return JointState{plant.time(), plant.measurement().q, plant.measurement().qd};
  };
  const auto cycle = [&](int n) {
    for (int k = 0; k < n; ++k) {
      plant.step({plant::InputMode::kTorque, sw.compute(state(), ref)});
    }
  };
  ASSERT_TRUE(sw.request("pd_gravity", {}, state(), ref).accepted);
  cycle(200);
  const SwitchResult r = sw.request("slotine_li", {}, state(), ref);
  ASSERT_TRUE(r.accepted) << r.reason;
  cycle(300);
  ASSERT_EQ(sw.active_name(), "slotine_li");
  const Eigen::VectorXd moved = sw.active()->parameter_estimate()->estimate;
  EXPECT_NE(moved, model::parameters(guess));
  ASSERT_TRUE(sw.request("slotine_li", {}, state(), ref).accepted);
  (void)sw.compute(state(), ref);
  EXPECT_EQ(sw.num_swaps(), 3);
  // One cycle of the new instance: its estimate moved one step from p0, not from `moved`.
  const Eigen::VectorXd fresh = sw.active()->parameter_estimate()->estimate;
  EXPECT_LT((fresh - model::parameters(guess)).norm(), (moved - model::parameters(guess)).norm());
}

// A reference model whose P_m is not positive definite (4 k1 <= k2^2) is refused naming 'k1',
// and the refusal leaves the law computing as it did (its gains unchanged).
TEST(AdaptiveLaws, ReferenceModelWithoutLyapunovMatrixIsRefusedAndLeavesTheLaw) {
  const model::RobotDescription pendulum = load_shipped("pendulum_1dof");
  const model::RobotDescription arm = load_shipped("planar_2link");
  struct Case {
    const char* law;
    const model::RobotDescription* robot;
  };
  for (const Case& c : {Case{"mrac_1dof", &pendulum}, Case{"adaptive_computed_torque", &arm},
                        Case{"craig_hsu_sastry", &arm}}) {
    const auto law = default_registry().create(c.law);
    const ControlContext ctx = context_with(c.robot->model, c.robot->model);
    ASSERT_TRUE(law->configure(ctx, {}).ok) << c.law;
    const int n = c.robot->model.dof();
    const JointState x{0.0, Eigen::VectorXd::Constant(n, 0.1), Eigen::VectorXd::Constant(n, 0.2)};
    const Reference r{Eigen::VectorXd::Constant(n, 0.4), {}, {}, {}, {}};
    law->activate(x, r);
    const Eigen::VectorXd before = law->compute(x, r);
    const ConfigureResult refused = law->configure(ctx, {{"k1", {2.0}}, {"k2", {3.0}}});
    EXPECT_FALSE(refused.ok) << c.law;
    EXPECT_NE(refused.reason.find("'k1'"), std::string::npos) << refused.reason;
    law->activate(x, r);
    EXPECT_EQ(law->compute(x, r), before) << c.law;
  }
}

}  // namespace
}  // namespace arm::controller
