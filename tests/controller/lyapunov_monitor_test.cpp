// LyapunovMonitor: the on-line check that a certified law's V behaves as its proof says. Quiet on
// an exact decay, and a destabilising change the law does not know about is flagged.
#include "arm/controller/lyapunov_monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <optional>

#include "../model/test_support.hpp"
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
    const LyapunovVerdict r = m.update({t, v, -2.0 * v, true});
    ASSERT_FALSE(r.violated) << r.reason;
    if (k > 0) {
      ASSERT_TRUE(r.checked);
    }
  }
  m.reset();
  int flagged_at = -1;
  for (int k = 0; k <= 10; ++k) {
    const double t = 1e-3 * k, v = std::exp(t);
    const LyapunovVerdict r = m.update({t, v, -2.0 * v, true});
    if (r.violated && flagged_at < 0) {
      flagged_at = k;
      EXPECT_NE(r.reason.find("consecutive"), std::string::npos) << r.reason;
    }
  }
  EXPECT_EQ(flagged_at, 3);
  // Not certified: never tested, never flagged (the law claims nothing).
  m.reset();
  for (int k = 0; k <= 10; ++k) {
    EXPECT_FALSE(m.update({1e-3 * k, std::exp(1e-3 * k), -1.0, false}).violated);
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
      const LyapunovVerdict r = m.update({1e-3 * k, 1e-32 + 6.2e-36 * k, -2.9e-34, true});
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
      (void)m.update({1e-3 * k, v, std::nullopt, true});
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
    const LyapunovVerdict r = m.update({1e-3 * k, v, -2.0 * v, true});
    if (r.checked && first_checked < 0) first_checked = k;
    if (r.violated && flagged_at < 0) flagged_at = k;
  }
  EXPECT_EQ(first_checked, 3);
  EXPECT_EQ(flagged_at, 5);
}

// A first time at which the monitor flags the trace, or -1.
double first_violation(const testing::Trace& trace) {
  LyapunovMonitor m;
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    const auto& r = trace.lyapunov[k];
    if (m.update({trace.t[k], r.value, r.derivative, r.certified}).violated) return trace.t[k];
  }
  return -1.0;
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
