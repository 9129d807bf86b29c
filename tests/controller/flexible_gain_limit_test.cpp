// Sec. 2.2.3's warning: "the presence of higher order dynamics than modeled in (2) will virtually
// guarantee that gain increases past a certain magnitude ... destabilize the closed loop". The
// 1-DOF arm with its flexible transmission switched on (Koditschek (1987), eq. 18: the rotor is its
// own state, joined to the link by a spring K_t and damper B_t) under PD set-point control (eq. 3)
// whose gains are all scaled by one factor g: the rigid model of eq. 2 is stable for every g, the
// plant is not. The critical g is found by bisection on the plant library and compared with the
// prediction from the linearised rigid-plus-spring model, sampled as the controller samples it.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>
#include <iostream>
#include <unsupported/Eigen/MatrixFunctions>

#include "../model/test_support.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"
#include "closed_loop.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using testing::flexible_options;
using testing::soft_arm;
using testing::SoftArm;

// Base gains: natural frequency 10 rad/s, damping ratio 0.7 on the rigid arm of eq. 2 (link and
// rotor inertia together).
ParameterValues gains(const SoftArm& a, double g) {
  const double m = a.jl + a.jm, w = 10.0;
  return {{"kp", {g * m * w * w}}, {"kd", {g * 2.0 * 0.7 * w * m}}};
}

// Largest eigenvalue modulus of the sampled loop: x = (q, q', th, th') with the rotor angle th
// on the joint side, tau held over each dt (zero-order hold) and computed from (q, q') at the
// sample, as the plant and run_closed_loop do.
double sampled_spectral_radius(const SoftArm& a, double g, double dt) {
  Eigen::Matrix4d A;
  A << 0, 1, 0, 0,                                       //
      -a.k / a.jl, -a.b / a.jl, a.k / a.jl, a.b / a.jl,  //
      0, 0, 0, 1,                                        //
      a.k / a.jm, a.b / a.jm, -a.k / a.jm, -a.b / a.jm;
  Eigen::Matrix<double, 5, 5> aug = Eigen::Matrix<double, 5, 5>::Zero();
  aug.topLeftCorner<4, 4>() = A * dt;
  aug(3, 4) = dt / a.jm;  // tau acts on the rotor
  const Eigen::Matrix<double, 5, 5> e = aug.exp();
  const Eigen::Matrix4d ad = e.topLeftCorner<4, 4>();
  const Eigen::Vector4d bd = e.topRightCorner<4, 1>();
  const ParameterValues p = gains(a, g);
  Eigen::RowVector4d f;
  f << p.at("kp")[0], p.at("kd")[0], 0, 0;  // tau = -kp q - kd q' (set point 0)
  const Eigen::Matrix4d closed = ad - bd * f;
  return closed.eigenvalues().cwiseAbs().maxCoeff();
}

// The same model in continuous time: the largest real part of the closed-loop poles.
double continuous_abscissa(const SoftArm& a, double g) {
  const ParameterValues p = gains(a, g);
  const double kp = p.at("kp")[0], kd = p.at("kd")[0];
  Eigen::Matrix4d A;
  A << 0, 1, 0, 0,                                       //
      -a.k / a.jl, -a.b / a.jl, a.k / a.jl, a.b / a.jl,  //
      0, 0, 0, 1,                                        //
      (a.k - kp) / a.jm, (a.b - kd) / a.jm, -a.k / a.jm, -a.b / a.jm;
  return A.eigenvalues().real().maxCoeff();
}

// On the plant: from a 0.01 rad error, does the error grow? Compares the peak |e| of the window
// [4, 5] s with that of [2, 3] s; a growing mode makes the ratio exceed 1. The windows start
// late so that the rigid-body modes (decay rate ~7 /s near the critical gain, e^-14 by 2 s) have
// died out and only the transmission mode is left in both.
bool unstable_on_plant(const SoftArm& a, double g, bool flexible = true) {
  plant::PlantOptions o = flexible_options();
  o.flexible = flexible;
  plant::Plant plant(a.robot, o);
  plant.set_state(Eigen::VectorXd::Constant(1, 0.01), Eigen::VectorXd::Zero(1));
  auto law = default_registry().create("pd_setpoint");
  ControlContext c;
  c.model = a.robot.model;
  c.dt = plant.dt();
  const ConfigureResult r = law->configure(c, gains(a, g));
  EXPECT_TRUE(r.ok) << r.reason;
  const auto trace =
      testing::run_closed_loop(plant, *law, testing::set_point(Eigen::VectorXd::Zero(1)), 5.0);
  double early = 0.0, late = 0.0;
  for (std::size_t i = 0; i < trace.t.size(); ++i) {
    const double e = std::abs(trace.error[i][0]);
    if (!std::isfinite(e)) return true;
    if (trace.t[i] >= 2.0 && trace.t[i] < 3.0) early = std::max(early, e);
    if (trace.t[i] >= 4.0) late = std::max(late, e);
  }
  return late > early || early > 0.1;  // growing, or already far beyond the 0.01 rad start
}

// Bisection for the boundary between stable (lo) and unstable (hi) on log g.
double bisect(const std::function<bool(double)>& unstable, double lo, double hi, double rel) {
  EXPECT_FALSE(unstable(lo));
  EXPECT_TRUE(unstable(hi));
  while (hi / lo > 1.0 + rel) {
    const double mid = std::sqrt(lo * hi);
    (unstable(mid) ? hi : lo) = mid;
  }
  return std::sqrt(lo * hi);
}

// Tolerance 3 %: the plant integrates the spring with its own sub-stepped scheme (one sub-step
// at w h = 0.16 here; measured 0.7 % low, 0.1 % with 16 sub-steps) and the critical gain hangs on
// the mode's small damping, while the prediction discretises the linear model exactly; the
// bisection itself stops at 0.5 %.
TEST(FlexibleGainLimit, HighGainPdDestabilisesTheFlexibleJointWherePredicted) {
  const SoftArm a = soft_arm();
  const double dt = flexible_options().dt;
  const double predicted =
      bisect([&](double g) { return sampled_spectral_radius(a, g, dt) > 1.0; }, 1.0, 1e4, 1e-4);
  const double continuous =
      bisect([&](double g) { return continuous_abscissa(a, g) > 0.0; }, 1.0, 1e5, 1e-4);
  const double measured = bisect([&](double g) { return unstable_on_plant(a, g); }, predicted / 4.0,
                                 predicted * 4.0, 5e-3);
  const ParameterValues crit = gains(a, measured);
  std::cout << "flexible 1-DOF arm (mode " << std::sqrt(a.k * (1 / a.jl + 1 / a.jm)) / (2 * M_PI)
            << " Hz): critical gain factor " << measured << " on the plant (kp " << crit.at("kp")[0]
            << " N m/rad, kd " << crit.at("kd")[0] << " N m s/rad), " << predicted
            << " predicted by the sampled linear model, " << continuous << " in continuous time\n";
  EXPECT_NEAR(measured / predicted, 1.0, 0.03);
  // Without the spring (rigid gear, eq. 2 with the rotor's inertia added) the same gains, and
  // ten times them, are stable: the limit is the transmission's.
  EXPECT_FALSE(unstable_on_plant(a, measured * 1.1, false));
  EXPECT_FALSE(unstable_on_plant(a, measured * 10.0, false));
}

}  // namespace
}  // namespace arm::controller
