// LyapunovMonitor: the on-line check that a certified law's V behaves as its proof says. Quiet on
// an exact decay, and a destabilising change the law does not know about is flagged.
#include "arm/controller/lyapunov_monitor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <optional>
#include <vector>

#include "../model/test_support.hpp"
#include "arm/controller/reference_trajectory.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/parameters.hpp"
#include "closed_loop.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using testing::rigid_plant_options;
using testing::run_closed_loop;

// V = exp(-2 t) with the exact V' = -2 V, sampled at 1 ms: the measured slope is the mean of V'
// over each interval, within (2 dt)^2 / 12 = 3e-7 relative of the trapezoid mean: never flagged.
// The same samples labelled with V' = -2 V while V actually grows as exp(+t): flagged exactly at
// the third interval (persistence 3), with a reason naming the numbers.
TEST(LyapunovMonitor, QuietOnAnExactDecayAndFlagsARiseAfterItsPersistence) {
  LyapunovMonitor m;
  for (int k = 0; k <= 5000; ++k) {
    const double t = 1e-3 * k, v = std::exp(-2.0 * t);
    const LyapunovVerdict r = m.update({t, v, -2.0 * v, true, std::nullopt});
    ASSERT_FALSE(r.violated) << r.reason;
    if (k > 0) {
      ASSERT_TRUE(r.checked);
    }
  }
  m.reset();
  int flagged_at = -1;
  for (int k = 0; k <= 10; ++k) {
    const double t = 1e-3 * k, v = std::exp(t);
    const LyapunovVerdict r = m.update({t, v, -2.0 * v, true, std::nullopt});
    if (r.violated && flagged_at < 0) {
      flagged_at = k;
      EXPECT_NE(r.reason.find("consecutive"), std::string::npos) << r.reason;
    }
  }
  EXPECT_EQ(flagged_at, 3);
  // Not certified: never tested, never flagged (the law claims nothing).
  m.reset();
  for (int k = 0; k <= 10; ++k) {
    EXPECT_FALSE(m.update({1e-3 * k, std::exp(1e-3 * k), -1.0, false, std::nullopt}).violated);
  }
}

// Noise at rest: an arm that starts at its set point has V made of rounding alone, so its peak
// is noise too and the relative floor (1e-6 of the peak) does not silence it. The report that
// prompted the absolute floor ("V' measured 6.2e-33 > predicted -2.9e-34 + tolerance 7.2e-35"):
// V near 1e-32 J (1.2e-31 J at most in that run) rising by 6.2e-36 J per 1 ms cycle while the
// law predicts V' = -2.9e-34 J/s. Without an absolute floor it is flagged on every cycle from the
// third (so the sequence does trip the test); with the default floor it is never tested.
TEST(LyapunovMonitor, RoundingNoiseAtRestBelowTheAbsoluteFloorIsNeverTested) {
  for (const double floor : {LyapunovMonitorOptions{}.absolute_floor, 0.0}) {
    LyapunovMonitorOptions o;
    o.absolute_floor = floor;
    LyapunovMonitor m(o);
    long checked = 0;
    for (int k = 0; k <= 6000; ++k) {
      const LyapunovVerdict r =
          m.update({1e-3 * k, 1e-32 + 6.2e-36 * k, -2.9e-34, true, std::nullopt});
      checked += r.checked ? 1 : 0;
    }
    if (floor > 0.0) {
      EXPECT_EQ(m.violations(), 0);
      EXPECT_EQ(checked, 0);
    } else {
      EXPECT_GT(m.violations(), 1000) << "without the floor the noise is flagged";
    }
  }
  // Uneven noise: V drawn from [0, 1e-28) J (some 1000 times that run's largest) by a fixed LCG
  // (no seed to vary), V' <= 0 claimed (no prediction). Without the floor, runs of three rises
  // (one in eight) are flagged many times; with it, never.
  for (const double floor : {LyapunovMonitorOptions{}.absolute_floor, 0.0}) {
    LyapunovMonitorOptions o;
    o.absolute_floor = floor;
    LyapunovMonitor m(o);
    std::uint64_t x = 12345;
    for (int k = 0; k <= 6000; ++k) {
      x = x * 6364136223846793005ULL + 1442695040888963407ULL;
      const double v = 1e-28 * static_cast<double>(x >> 11) * 0x1.0p-53;
      (void)m.update({1e-3 * k, v, std::nullopt, true, std::nullopt});
    }
    if (floor > 0.0) {
      EXPECT_EQ(m.violations(), 0);
    } else {
      EXPECT_GT(m.violations(), 10);
    }
  }
}

// A genuine rise from rest: V grows tenfold per 1 ms cycle from 3e-21 J (below the floor) while
// the law claims V' = -2 V. The intervals below the floor are not tested; from the first one
// that reaches above it (k = 3, V = 3e-18 J) the rise is tested, and flagged after the
// persistence (3 intervals: k = 5). The floor does not hide a rise that leaves the noise.
TEST(LyapunovMonitor, ARiseFromRestAboveTheAbsoluteFloorIsFlaggedAfterItsPersistence) {
  LyapunovMonitor m;
  int first_checked = -1, flagged_at = -1;
  for (int k = 0; k <= 8; ++k) {
    const double v = 3e-21 * std::pow(10.0, k);
    const LyapunovVerdict r = m.update({1e-3 * k, v, -2.0 * v, true, std::nullopt});
    if (r.checked && first_checked < 0) first_checked = k;
    if (r.violated && flagged_at < 0) flagged_at = k;
  }
  EXPECT_EQ(first_checked, 3);
  EXPECT_EQ(flagged_at, 5);
}

// A first time at which the monitor flags the trace, or -1. As the controller node feeds it:
// with the law's half-step rate unless `half_step` is false.
double first_violation(const testing::Trace& trace, bool half_step = true) {
  LyapunovMonitor m;
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    const auto& r = trace.lyapunov[k];
    const std::optional<double> rate = half_step ? r.half_step_rate : std::nullopt;
    if (m.update({trace.t[k], r.value, r.derivative, r.certified, rate}).violated)
      return trace.t[k];
  }
  return -1.0;
}

// How many intervals the monitor flags along the trace.
long violations(const testing::Trace& trace, bool half_step) {
  LyapunovMonitor m;
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    const auto& r = trace.lyapunov[k];
    const std::optional<double> rate = half_step ? r.half_step_rate : std::nullopt;
    (void)m.update({trace.t[k], r.value, r.derivative, r.certified, rate});
  }
  return m.violations();
}

// Computed torque (eq. 32, h = I) with the exact model on the rigid Panda tracking what the
// planner publishes after a stall: a trapezoidal-velocity move (planner/motion
// time_parameterization: accelerate, cruise, decelerate, q'' piecewise constant) sampled as the
// controller node samples it (cubic Hermite between the knots). The plant's q' is the mean
// velocity over its last step (it advances q by dt q'(t + dt)), so along the samples
// d/dt e = e' + (dt/2) q'': with Kp = 100, Kd = 20 that holds |e| near (dt/2) Kd |q''| / Kp and V
// rises where V' = -e'^T Kd e' predicts a fall. Without the half-step term the monitor flags
// most of the move (1782 of 2704 reports in the supervisor_wall_panda scenario); with it, none.
TEST(LyapunovMonitor, ComputedTorqueTrackingATrapezoidalMoveIsNotFlaggedForTheHalfStep) {
  const model::RobotDescription robot = load_shipped("panda");
  const int n = robot.model.dof();
  Eigen::VectorXd q0(n), delta(n);
  q0 << 0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8;
  delta << 0.8, 0.6, -0.7, 0.9, 0.8, -0.6, 0.9;  // [rad]
  // Path parameter s: 0.4 s at s'' = 2.5 1/s^2, 0.6 s at s' = 1 1/s, 0.4 s braking; |q''| up to
  // 2.5 |delta| = 5.3 rad/s^2, |q'| up to 2.1 rad/s.
  const double a = 2.5, ta = 0.4, tc = 0.6, sa = 0.5 * a * ta * ta, v = a * ta;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const double t0 = 0.2;  // [s] at rest first
  std::vector<TrajectoryKnot> knots = {
      {0.0, q0, zero, zero},
      {t0, q0, zero, a * delta},
      {t0 + ta, q0 + sa * delta, v * delta, zero},
      {t0 + ta + tc, q0 + (sa + v * tc) * delta, v * delta, -a * delta},
      {t0 + 2 * ta + tc, q0 + (2 * sa + v * tc) * delta, zero, zero}};
  auto reference = [&](double t) { return sample_trajectory(knots, Interpolation::kCubic, t); };
  auto law = default_registry().create("computed_torque");
  ControlContext c;
  c.model = robot.model;
  c.robot_model = c.model;
  ASSERT_TRUE(law->configure(c, {{"kp", {100.0}}, {"kd", {20.0}}}).ok);
  plant::Plant plant(robot, rigid_plant_options());
  plant.set_state(q0, zero);
  const auto trace = run_closed_loop(plant, *law, reference, 2.0);
  ASSERT_TRUE(trace.always_certified()) << "the exact model: the law claims its certificate";
  const long with_half_step = violations(trace, true);
  const long without = violations(trace, false);
  double largest = 0.0;  // max |q - q_r| (Euclidean over the joints) [rad]
  for (const auto& e : trace.error) largest = std::max(largest, e.norm());
  std::cout << "computed torque on a trapezoidal move: max |e| " << largest
            << " rad; flagged intervals " << without << " without the half-step term, "
            << with_half_step << " with it\n";
  // The offset is real and of the size the half step predicts: (dt/2) Kd |q''| / Kp = 5.3e-4 rad
  // once settled at the largest |q''| (5.2e-4 measured: 0.4 s is two time constants of the
  // error); a factor of 2 either way allows for the transients at the switches.
  EXPECT_GT(largest, 2.5e-4);
  EXPECT_LT(largest, 1.1e-3);
  EXPECT_GT(without, 100);
  EXPECT_EQ(with_half_step, 0);
}

// Computed torque (eq. 32) whose model has every inertial parameter at half the robot's, and is
// told that model is exact (context.robot_model = its own model), so it claims V' = -e'^T Kd e'
// on the planar 2-link following a 0.5 rad, 1 rad/s sine on both joints. The monitor flags it
// within 0.5 s (it needs a few cycles of the error the wrong feed-forward creates); the same law
// with the true model is quiet over the same 5 s.
TEST(LyapunovMonitor, ComputedTorqueWithAFiftyPercentModelErrorIsFlaggedWithinHalfASecond) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  const model::Model wrong =
      model::with_parameters(robot.model, 0.5 * model::parameters(robot.model));
  auto sine = [](double t) {
    Reference r;
    r.q = Eigen::VectorXd::Constant(2, 0.5 * std::sin(t));
    r.qd = Eigen::VectorXd::Constant(2, 0.5 * std::cos(t));
    r.qdd = Eigen::VectorXd::Constant(2, -0.5 * std::sin(t));
    return r;
  };
  for (const bool exact : {true, false}) {
    auto law = default_registry().create("computed_torque");
    ControlContext c;
    c.model = exact ? robot.model : wrong;
    c.robot_model = c.model;
    ASSERT_TRUE(law->configure(c, {{"kp", {100.0}}, {"kd", {20.0}}}).ok);
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(Eigen::Vector2d(0.2, -0.1), Eigen::VectorXd::Constant(2, 0.5));
    const auto trace = run_closed_loop(plant, *law, sine, 5.0);
    ASSERT_TRUE(trace.always_certified()) << "the law must believe its model";
    const double t = first_violation(trace);
    std::cout << "computed torque, " << (exact ? "exact" : "50 % inertial") << " model: "
              << (t < 0 ? std::string("no violation") : "flagged at t = " + std::to_string(t))
              << "\n";
    if (exact) {
      EXPECT_LT(t, 0.0);
    } else {
      EXPECT_GE(t, 0.0);
      EXPECT_LT(t, 0.5);
    }
  }
}

// Sec. 2.2.3 seen on line: PD (eq. 3) on the soft-transmission 1-DOF arm at 1.5 times its
// critical gain (controller_flexible_gain_limit_test finds that factor, 1.12, by bisection).
// The law claims V' = -kd q'^2 for the rigid arm of eq. 2 (no gravity torque: certified), but
// the link is driven by the spring, not by the commanded torque: the certificate is wrong for
// this plant at every gain, and the monitor says so within 20 ms (13 ms measured, at 0.1x,
// 0.3x, 0.5x, 0.9x and 1.5x the critical gain alike), long before the unstable mode grows.
TEST(LyapunovMonitor, RigidArmCertificateOnAFlexibleJointIsFlaggedAtOnce) {
  const testing::SoftArm a = testing::soft_arm();
  const double m = a.jl + a.jm, w = 10.0;
  const double g = 1.5 * 1.12;
  auto law = default_registry().create("pd_setpoint");
  ControlContext c;
  c.model = a.robot.model;
  ASSERT_TRUE(law->configure(c, {{"kp", {g * m * w * w}}, {"kd", {g * 2.0 * 0.7 * w * m}}}).ok);
  plant::Plant plant(a.robot, testing::flexible_options());
  plant.set_state(Eigen::VectorXd::Constant(1, 0.01), Eigen::VectorXd::Zero(1));
  const auto trace =
      run_closed_loop(plant, *law, testing::set_point(Eigen::VectorXd::Zero(1)), 3.0);
  ASSERT_TRUE(trace.always_certified());
  const double t = first_violation(trace);
  std::cout << "PD (rigid certificate) on the flexible joint: flagged at t = " << t << " s\n";
  EXPECT_GE(t, 0.0);
  EXPECT_LT(t, 0.02);
}

}  // namespace
}  // namespace arm::controller
