// Koditschek (1987)'s claims about its classical laws, each on the arm the text names, on
// the rigid-body plant (rigid_plant_options: motors, friction, saturation and hard stops off,
// because the claims are about eq. 15; the actuator layer's reflected rotor inertia and
// friction are not in the model's M and k).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "../model/test_support.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/kinematics.hpp"
#include "arm/model/parameters.hpp"
#include "closed_loop.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using testing::rigid_plant_options;
using testing::run_closed_loop;
using testing::set_point;

std::unique_ptr<ControlLaw> configured(const std::string& law, const model::Model& controller,
                                       const model::Model& robot, const ParameterValues& v) {
  auto l = default_registry().create(law);
  ControlContext c;
  c.model = controller;
  c.robot_model = robot;
  c.dt = rigid_plant_options().dt;
  const ConfigureResult r = l->configure(c, v);
  EXPECT_TRUE(r.ok) << r.reason;
  return l;
}

std::vector<double> as_vector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

// A robot whose every inertial parameter is scaled: M scales by `factor` (M is linear in p).
model::RobotDescription scaled(model::RobotDescription robot, double factor) {
  robot.model = model::with_parameters(robot.model, factor * model::parameters(robot.model));
  return robot;
}

// ---------------------------------------------------------------------------------------------
// Sec. 2.2.1, eq. 3 and 5: PD on the 1-DOF arm converges from +-3 rad for ANY positive M, and
// the energy V = 1/2 M th'^2 + 1/2 kp e^2 never increases. The gains are fixed (w = 10 rad/s,
// zeta = 0.7 on the shipped M); the plant's M is scaled 0.25x, 1x, 4x under the same law.
// Tolerances: convergence |e| < 1e-3 rad after 10 s (the slowest case, 4x M, decays as
// exp(-kd t / (2 M)) = exp(-1.75 t)/s: 3 rad x 2.5e-8); V may rise above a value it reached by
// at most 1e-6 V(0): the plant integrates M th'' = tau semi-implicitly, whose energy error on
// an oscillator is bounded by ~ (w dt)/2 of the oscillating energy and does not accumulate; at
// the turning points, where only a rise could show, the measured rise is below 1e-9 V(0).
TEST(PaperClaims, PdOnThePendulumConvergesFromPlusMinus3RadAndVNeverIncreases) {
  const model::RobotDescription shipped = load_shipped("pendulum_1dof");
  model::Data d(shipped.model);
  const double m = model::mass_matrix(shipped.model, d, Eigen::VectorXd::Zero(1))(0, 0);
  const double w = 10.0;
  const ParameterValues gains{{"kp", {m * w * w}}, {"kd", {2.0 * 0.7 * w * m}}};
  for (const double factor : {0.25, 1.0, 4.0}) {
    for (const double e0 : {-3.0, 3.0}) {
      const model::RobotDescription robot = scaled(shipped, factor);
      auto law = configured("pd_setpoint", robot.model, robot.model, gains);
      plant::Plant plant(robot, rigid_plant_options());
      plant.set_state(Eigen::VectorXd::Constant(1, e0), Eigen::VectorXd::Zero(1));
      const auto trace = run_closed_loop(plant, *law, set_point(Eigen::VectorXd::Zero(1)), 10.0);
      EXPECT_TRUE(trace.always_certified()) << trace.lyapunov.front().reason;
      EXPECT_LT(trace.max_error_after(9.9), 1e-3) << "M x " << factor << ", e0 " << e0;
      const double v0 = trace.lyapunov.front().value;
      EXPECT_LE(trace.max_rise_of_v(), 1e-6 * v0) << "M x " << factor << ", e0 " << e0;
      std::cout << "PD pendulum, M x " << factor << ", e0 = " << e0
                << " rad: final |e| = " << trace.max_error_after(9.9)
                << " rad, max rise of V / V0 = " << trace.max_rise_of_v() / v0 << "\n";
    }
  }
}

// The impulses of sec. 2.1.2 need the paper's ideal actuator: with the robot file's torque limit
// (0.076 N m on the Qube-Servo's amplifier) the default cruise speed's stop impulse (M v / dt =
// 0.23 N m) is refused, naming the parameter; a slow enough cruise is accepted.
TEST(PaperClaims, OpenLoopImpulsesMustFitTheTorqueLimit) {
  const model::RobotDescription robot = load_shipped("pendulum_1dof");
  ControlContext c{robot.model, robot.model, rigid_plant_options().dt, Eigen::VectorXd(1)};
  c.torque_limit[0] = *robot.actuators[0].limits.torque;
  auto law = default_registry().create("open_loop_impulse");
  const ConfigureResult r = law->configure(c, {});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("'cruise_speed'"), std::string::npos) << r.reason;
  std::cout << r.reason << "\n";
  EXPECT_TRUE(law->configure(c, {{"cruise_speed", {0.2}}}).ok);
}

// ---------------------------------------------------------------------------------------------
// Sec. 2.1.2: open loop with M-hat = 1.1 M from a moving start x20 = 0.5 rad/s. After the stop
// impulse the arm keeps the velocity (1 - M-hat/M) x20 = -0.05 rad/s: the error grows linearly.
// Tolerances: that velocity to 1e-9 rad/s (the plant applies a constant torque over each step,
// which changes the velocity exactly; what remains is rounding); linear growth: the error's
// slope between 1 s and 3 s after the stop equals that velocity to 1e-9 rad/s (free motion);
// with the exact M-hat the error after the stop is below (v + |x20|) dt = 1.5e-3 rad (each of
// the two finite pulses moves the arm differently from the ideal impulse by < (v+|x20|) dt / 2).
TEST(PaperClaims, OpenLoopWithTenPercentInertiaErrorDriftsLinearly) {
  const model::RobotDescription robot = load_shipped("pendulum_1dof");
  const double x20 = 0.5;
  const double target = 1.0;
  for (const double ratio : {1.0, 1.1}) {
    const model::Model m_hat =
        model::with_parameters(robot.model, ratio * model::parameters(robot.model));
    auto law = configured("open_loop_impulse", m_hat, robot.model, {{"cruise_speed", {1.0}}});
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, x20));
    const auto trace =
        run_closed_loop(plant, *law, set_point(Eigen::VectorXd::Constant(1, target)), 5.0);
    // The stop impulse is at ~ t* = (target - x10) / v = 1 s; look from 1.5 s on.
    const auto at = [&](double t) {
      return static_cast<std::size_t>(std::llround(t / rigid_plant_options().dt));
    };
    // Activation from the moving state fires the start impulse M-hat (v - x20) / dt at once.
    model::Data d(m_hat);
    const double m_hat_value = model::mass_matrix(m_hat, d, Eigen::VectorXd::Zero(1))(0, 0);
    EXPECT_NEAR(trace.tau.front()[0], m_hat_value * (1.0 - x20) / rigid_plant_options().dt,
                1e-12 * m_hat_value / rigid_plant_options().dt);
    const double drift = (1.0 - ratio) * x20;
    EXPECT_NEAR(trace.qd[at(1.5)][0], drift, 1e-9) << "M-hat/M = " << ratio;
    const double slope = (trace.error[at(4.5)][0] - trace.error[at(2.5)][0]) / 2.0;
    EXPECT_NEAR(slope, drift, 1e-9);
    if (ratio == 1.0) {
      EXPECT_LT(trace.max_error_after(1.5), 1.5e-3);
    } else {
      EXPECT_GT(std::abs(trace.error[at(4.5)][0]), std::abs(trace.error[at(2.5)][0]) + 0.09);
    }
    EXPECT_FALSE(trace.lyapunov.back().certified);
    std::cout << "open loop, M-hat/M = " << ratio << ": error at 2.5 s " << trace.error[at(2.5)][0]
              << " rad, at 4.5 s " << trace.error[at(4.5)][0] << " rad, drift "
              << trace.qd[at(4.5)][0] << " rad/s (sec. 2.1.2: " << drift << ")\n";
  }
}

// Per-joint gains for the PUMA from its own model (the test's choice, not the library's):
// stiffness w^2 max_q M_ii plus 2 max_q |k_i| per rad (so that the uncompensated PD, below,
// settles within a fraction of a radian), damping critical on the largest inertia.
ParameterValues puma_gains(const model::Model& m, double w, double scale) {
  model::Data d(m);
  std::mt19937 rng(5);
  Eigen::VectorXd m_max = Eigen::VectorXd::Zero(m.dof());
  Eigen::VectorXd k_max = Eigen::VectorXd::Zero(m.dof());
  for (int s = 0; s < 200; ++s) {
    const Eigen::VectorXd q = model::testing::random_configuration(m, rng);
    m_max = m_max.cwiseMax(model::mass_matrix(m, d, q).diagonal());
    k_max = k_max.cwiseMax(model::gravity(m, d, q).cwiseAbs());
  }
  const Eigen::VectorXd kp = scale * (w * w * m_max + 2.0 * k_max);
  const Eigen::VectorXd kd = 2.0 * (kp.cwiseProduct(m_max)).cwiseSqrt();
  return {{"kp", as_vector(kp)}, {"kd", as_vector(kd)}};
}

// ---------------------------------------------------------------------------------------------
// Theorem 3: PD with gravity cancellation (eq. 20) on the PUMA 560 converges to (q_d, 0) from
// 20 random starts (q uniform in the joint limits, q' uniform in +-0.5 rad/s, q_d random).
// Tolerances: |e| < 1e-4 rad after 5 s (slowest mode ~ kp/kd on the largest inertia, about
// w/2 = 5 /s: the initial error of <= 2 pi decays to ~1e-10; 1e-4 leaves room for the coupled
// modes); V may rise by at most 1e-6 V(0) (semi-implicit integration, as above).
TEST(PaperClaims, PdWithGravityCancellationOnThePumaConvergesFrom20RandomStarts) {
  const model::RobotDescription robot = load_shipped("puma560");
  const ParameterValues gains = puma_gains(robot.model, 10.0, 1.0);
  std::mt19937 rng(1987);
  double worst = 0.0, worst_rise = 0.0;
  for (int run = 0; run < 20; ++run) {
    const Eigen::VectorXd q0 = model::testing::random_configuration(robot.model, rng);
    const Eigen::VectorXd qd0 = model::testing::random_vector(robot.model.dof(), 0.5, rng);
    const Eigen::VectorXd target = model::testing::random_configuration(robot.model, rng);
    auto law = configured("pd_gravity", robot.model, robot.model, gains);
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(q0, qd0);
    const auto trace = run_closed_loop(plant, *law, set_point(target), 5.0);
    EXPECT_TRUE(trace.always_certified()) << trace.lyapunov.front().reason;
    EXPECT_LT(trace.max_error_after(4.99), 1e-4) << "run " << run;
    const double rise = trace.max_rise_of_v() / trace.lyapunov.front().value;
    EXPECT_LE(rise, 1e-6) << "run " << run;
    worst = std::max(worst, trace.max_error_after(4.99));
    worst_rise = std::max(worst_rise, rise);
  }
  std::cout << "PUMA PD + gravity, 20 starts: worst final |e| = " << worst
            << " rad, worst rise of V / V0 = " << worst_rise << "\n";
}

// Sec. 4.2.1: without gravity cancellation (decoupled joint PD, eq. 3 per joint) the PUMA
// settles with a steady-state error Kp e = -k(q), which falls as the gains rise (gains x1, x4,
// x16). Tolerances: settled means |q'| < 1e-3 rad/s over the last second; each x4 of the gains
// must at least halve the steady error (the linear estimate |e| ~ |Kp^-1 k| predicts a
// quarter; half leaves room for k(q) changing with the settled q).
TEST(PaperClaims, PdWithoutGravityCancellationOnThePumaHasASteadyErrorThatFallsWithGain) {
  const model::RobotDescription robot = load_shipped("puma560");
  const Eigen::VectorXd target = Eigen::VectorXd::LinSpaced(robot.model.dof(), 0.4, -0.3);
  double previous = 0.0;
  for (const double scale : {1.0, 4.0, 16.0}) {
    auto law =
        configured("pd_setpoint", robot.model, robot.model, puma_gains(robot.model, 10.0, scale));
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(target, Eigen::VectorXd::Zero(robot.model.dof()));
    const auto trace = run_closed_loop(plant, *law, set_point(target), 5.0);
    EXPECT_FALSE(trace.lyapunov.back().certified);
    EXPECT_NE(trace.lyapunov.back().reason.find("gravity"), std::string::npos);
    EXPECT_LT(trace.max_speed_after(4.0), 1e-3) << "gains x " << scale;
    const double steady = trace.error.back().norm();
    std::cout << "PUMA PD without gravity cancellation, gains x " << scale
              << ": steady |e| = " << steady << " rad\n";
    EXPECT_GT(steady, 0.0);
    if (previous > 0.0) {
      EXPECT_LT(steady, 0.5 * previous) << "gains x " << scale;
    }
    previous = steady;
  }
}

// ---------------------------------------------------------------------------------------------
// Sec. 5.2.1, eq. 32 with h = I: computed torque with the exact model tracks a smooth reference
// (0.3 rad sinusoids at 1.5 rad/s on every joint of the PUMA, 0.05 rad initial error) with zero
// error after transients; with a model error it has no certificate and the error is bounded.
// Motors and friction are off because the exactness claim is about eq. 15: with motors on each
// joint carries the rotor's reflected inertia N^2 J_m (on the PUMA's wrist several times the
// link inertia) that the model's M lacks, and friction is a torque the model does not have;
// either makes the model inexact, i.e. the payload case.
model::Model with_payload(const model::Model& m, double mass) {
  Eigen::VectorXd p = model::parameters(m);
  const int last = m.dof() - 1;
  const Eigen::Vector3d c(0.0, 0.0, 0.1);  // [m] from the last body's origin
  Eigen::Matrix<double, 10, 1> payload;
  const Eigen::Matrix3d inertia =
      mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  payload << mass, mass * c.x(), mass * c.y(), mass * c.z(), inertia(0, 0), inertia(0, 1),
      inertia(0, 2), inertia(1, 1), inertia(1, 2), inertia(2, 2);
  p.segment<10>(10 * last) += payload;
  return model::with_parameters(m, p);
}

testing::ReferenceAt smooth_reference(const Eigen::VectorXd& centre) {
  return [centre](double t) {
    const auto n = centre.size();
    Reference r{centre, Eigen::VectorXd(n), Eigen::VectorXd(n), {}, {}};
    for (Eigen::Index i = 0; i < n; ++i) {
      const double a = 0.3, w = 1.5, phase = static_cast<double>(i);
      r.q[i] += a * std::sin(w * t + phase);
      r.qd[i] = a * w * std::cos(w * t + phase);
      r.qdd[i] = -a * w * w * std::sin(w * t + phase);
    }
    return r;
  };
}

// The law's commanded acceleration v of eq. 31 (for the disturbance estimate below).
Eigen::VectorXd ct_acceleration(const Reference& r, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd, double kp, double kd) {
  return r.qdd + kd * (r.qd - qd) + kp * (r.q - q);
}

constexpr double kCtKp = 100.0, kCtKd = 20.0;  // [1/s^2], [1/s]: w_n = 10 rad/s, zeta = 1
constexpr double kRefA = 0.3, kRefW = 1.5;     // [rad], [rad/s], as in smooth_reference

// (1) The claim of sec. 5.2.1 is about the continuous-time loop: eq. 32 applied at every instant.
// So here the law is evaluated at every stage of an RK4 integration of eq. 15 (the model library's
// forward dynamics, h = 1 ms): no hold. Tolerance: |e| < 1e-6 rad after 2 s (the claimed
// figure; the initial 0.05 rad decays as (1 + 10 t) exp(-10 t): 2e-9 at 2 s; RK4's error at
// h = 1 ms on motions of a few rad/s is far below). A zero-order hold of the same command over
// 1 ms instead leaves a first-order error (held torque while M(q) and B q' + k drift within the
// period): 1.9e-4 rad on the PUMA's wrist, halving with the period; the plant test (2) below.
TEST(PaperClaims, ComputedTorqueWithTheExactModelTracksToOneMicroradian) {
  const model::RobotDescription robot = load_shipped("puma560");
  const model::Model& m = robot.model;
  const auto reference = smooth_reference(Eigen::VectorXd::LinSpaced(m.dof(), 0.2, -0.4));
  auto law = configured("computed_torque", m, m, {{"kp", {kCtKp}}, {"kd", {kCtKd}}});
  model::Data d(m);
  const double h = rigid_plant_options().dt;
  // q'' of the closed loop at (t, q, q'): the law's torque through the forward dynamics.
  const auto closed_loop = [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    const Eigen::VectorXd tau = law->compute({t, q, qd}, reference(t));
    return Eigen::VectorXd(model::forward_dynamics(m, d, q, qd, tau));
  };
  Eigen::VectorXd q = reference(0.0).q + Eigen::VectorXd::Constant(m.dof(), 0.05);
  Eigen::VectorXd qd = reference(0.0).qd;
  law->activate({0.0, q, qd}, reference(0.0));
  double worst = 0.0;
  for (int k = 0; k <= 6000; ++k) {
    const double t = k * h;
    if (t >= 2.0) worst = std::max(worst, (q - reference(t).q).cwiseAbs().maxCoeff());
    ASSERT_TRUE(law->lyapunov({t, q, qd}, reference(t)).certified);
    const Eigen::VectorXd a1 = closed_loop(t, q, qd);
    const Eigen::VectorXd v2 = qd + 0.5 * h * a1;
    const Eigen::VectorXd a2 = closed_loop(t + 0.5 * h, q + 0.5 * h * qd, v2);
    const Eigen::VectorXd v3 = qd + 0.5 * h * a2;
    const Eigen::VectorXd a3 = closed_loop(t + 0.5 * h, q + 0.5 * h * v2, v3);
    const Eigen::VectorXd v4 = qd + h * a3;
    const Eigen::VectorXd a4 = closed_loop(t + h, q + h * v3, v4);
    q += h / 6.0 * (qd + 2.0 * v2 + 2.0 * v3 + v4);
    qd += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  }
  std::cout << "computed torque, exact model, continuous loop (RK4 of eq. 15): max |e| after 2 s = "
            << worst << " rad\n";
  EXPECT_LT(worst, 1e-6);
}

// (2) The same on the Bullet plant at 1 ms (rigid, motors and friction off). Here the plant's
// own integrator limits the result: Bullet steps semi-implicitly (q_{k+1} = q_k + dt q'_{k+1}),
// which adds (dt/2) q'' to the position's rate; through the error loop e'' + kd e' + kp e this
// is a forcing of the position equation with transfer (s + kd) / (s^2 + kd s + kp), so at the
// reference frequency the error is |G(j w)| (dt/2) A w^2 = 6.6e-5 rad, first order in dt. The
// test asserts that prediction with 20 % margin and that halving dt halves the error (ratio in
// [0.4, 0.6]): the residual is the plant's integration error, not the law's.
TEST(PaperClaims, ComputedTorqueWithTheExactModelOnTheBulletPlantIsLimitedByItsIntegrator) {
  const model::RobotDescription robot = load_shipped("puma560");
  const auto reference = smooth_reference(Eigen::VectorXd::LinSpaced(6, 0.2, -0.4));
  double previous = 0.0;
  for (const double dt : {1e-3, 5e-4}) {
    plant::PlantOptions options = rigid_plant_options();
    options.dt = dt;
    auto law = default_registry().create("computed_torque");
    ControlContext c{robot.model, robot.model, dt, {}};
    ASSERT_TRUE(law->configure(c, {{"kp", {kCtKp}}, {"kd", {kCtKd}}}).ok);
    plant::Plant plant(robot, options);
    plant.set_state(reference(0.0).q + Eigen::VectorXd::Constant(6, 0.05), reference(0.0).qd);
    const auto trace = run_closed_loop(plant, *law, reference, 4.0);
    const double w = kRefW;
    const double gain = std::hypot(w, kCtKd) / std::hypot(kCtKp - w * w, kCtKd * w);
    const double predicted = gain * 0.5 * dt * kRefA * w * w;
    const double measured = trace.max_error_after(2.0);
    std::cout << "computed torque, exact model, Bullet plant dt = " << dt
              << " s: max |e| after 2 s = " << measured << " rad (integrator prediction "
              << predicted << ")\n";
    EXPECT_TRUE(trace.always_certified());
    EXPECT_LT(measured, 1.2 * predicted);
    if (previous > 0.0) {
      EXPECT_GT(measured / previous, 0.4);
      EXPECT_LT(measured / previous, 0.6);
    }
    previous = measured;
  }
}

// (3) A 20 % payload error: the plant carries 2 kg at the flange, the controller's model 1.6 kg.
// The law must say it has no certificate, and the error must be what the model error makes it.
// With tau = M-hat(q) v + h-hat(q, q') (eq. 32, v = q_r'' + kd (q_r' - q') + kp (q_r - q)) and the
// robot's M q'' + h = tau, the loop is e'' + kd e' + kp e = d with
//   d = M^-1 [(M-hat - M) v + h-hat - h]                 (e = q - q_r)
// the acceleration the model error leaves, computed here from the two models at the recorded
// (q, q') and the v of eq. 31, not from the measured q'' (which would make any law pass). The
// test integrates that linear error system (RK4, 10 substeps per 1 ms, d held over each step as
// the plant holds tau) from e(0) = 0 and compares with the measured error after 0.5 s: measured
// 1.35e-4 rad apart on an error of 0.20 rad (0.07 %); asserted below 3e-4 rad, because what
// remains is first order in dt: the plant's semi-implicit bias (6.6e-5 rad with the exact
// model, test (2)) and the hold of d over the step, of the same order. From d also the bound of
// the critically damped loop (impulse response t exp(-10 t) > 0 with integral 1/kp):
// |e_i| <= max |d_i| / kp (measured 0.2030 against 0.2048 rad on the wrist), with a 1e-4 rad
// slack for the same bias. Negative control, checked by hand once: with computed_torque's kp
// 20 % below the configured one (a wrong law) the prediction misses by 0.045 rad and the bound
// fails on every joint but the first; a prediction that assumes the exact model (d = 0) misses
// by the error's own size (asserted > 1e-2 rad).
TEST(PaperClaims, ComputedTorqueWithATwentyPercentPayloadErrorHasThePredictedError) {
  const model::RobotDescription shipped = load_shipped("puma560");
  model::RobotDescription robot = shipped;
  robot.model = with_payload(shipped.model, 2.0);
  const model::Model m_hat = with_payload(shipped.model, 1.6);
  const auto reference = smooth_reference(Eigen::VectorXd::LinSpaced(6, 0.2, -0.4));
  auto law = configured("computed_torque", m_hat, robot.model, {{"kp", {kCtKp}}, {"kd", {kCtKd}}});
  plant::Plant plant(robot, rigid_plant_options());
  plant.set_state(reference(0.0).q, reference(0.0).qd);
  const auto trace = run_closed_loop(plant, *law, reference, 6.0);
  EXPECT_FALSE(trace.lyapunov.back().certified);
  EXPECT_NE(trace.lyapunov.back().reason.find("differs"), std::string::npos)
      << trace.lyapunov.back().reason;
  const double dt = rigid_plant_options().dt;
  model::Data data(robot.model), data_hat(m_hat);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  // The linear error system x = (e, e'), x' = (e', d - kd e' - kp e), d held over the step.
  Eigen::VectorXd e = Eigen::VectorXd::Zero(6), ed = Eigen::VectorXd::Zero(6);
  Eigen::VectorXd d_max = Eigen::VectorXd::Zero(6), e_max = Eigen::VectorXd::Zero(6);
  double worst_miss = 0.0, miss_if_exact = 0.0;
  for (std::size_t k = 0; k + 1 < trace.t.size(); ++k) {
    const Eigen::VectorXd& q = trace.q[k];
    const Eigen::VectorXd& qd = trace.qd[k];
    const Eigen::VectorXd v = ct_acceleration(reference(trace.t[k]), q, qd, kCtKp, kCtKd);
    const Eigen::MatrixXd m = model::mass_matrix(robot.model, data, q);
    const Eigen::MatrixXd mh = model::mass_matrix(m_hat, data_hat, q);
    const Eigen::VectorXd h = model::inverse_dynamics(robot.model, data, q, qd, zero);
    const Eigen::VectorXd hh = model::inverse_dynamics(m_hat, data_hat, q, qd, zero);
    const Eigen::VectorXd d = m.ldlt().solve((mh - m) * v + hh - h);
    d_max = d_max.cwiseMax(d.cwiseAbs());
    if (trace.t[k] >= 0.5) {
      worst_miss = std::max(worst_miss, (trace.error[k] - e).cwiseAbs().maxCoeff());
      miss_if_exact = std::max(miss_if_exact, trace.error[k].cwiseAbs().maxCoeff());
    }
    if (trace.t[k] >= 2.0) e_max = e_max.cwiseMax(trace.error[k].cwiseAbs());
    constexpr int kSub = 10;
    const double hs = dt / kSub;
    const auto acc = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& xd) {
      return Eigen::VectorXd(d - kCtKd * xd - kCtKp * x);
    };
    for (int i = 0; i < kSub; ++i) {
      const Eigen::VectorXd a1 = acc(e, ed);
      const Eigen::VectorXd v2 = ed + 0.5 * hs * a1;
      const Eigen::VectorXd a2 = acc(e + 0.5 * hs * ed, v2);
      const Eigen::VectorXd v3 = ed + 0.5 * hs * a2;
      const Eigen::VectorXd a3 = acc(e + 0.5 * hs * v2, v3);
      const Eigen::VectorXd v4 = ed + hs * a3;
      const Eigen::VectorXd a4 = acc(e + hs * v3, v4);
      e += hs / 6.0 * (ed + 2.0 * v2 + 2.0 * v3 + v4);
      ed += hs / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    }
  }
  const Eigen::VectorXd bound = d_max / kCtKp;
  std::cout << "computed torque, 20 % payload error: max |e_i| after 2 s = " << e_max.transpose()
            << " rad; bound max|d_i|/kp (d from the model difference) = " << bound.transpose()
            << " rad; measured - predicted error after 0.5 s: " << worst_miss
            << " rad (the measured error itself: " << miss_if_exact << " rad)\n";
  EXPECT_LT(worst_miss, 3e-4) << "the error is not the one the model error predicts";
  EXPECT_GT(miss_if_exact, 1e-2) << "a 20 % payload error should show";
  for (int i = 0; i < 6; ++i) EXPECT_LE(e_max[i], bound[i] + 1e-4) << "joint " << i;
}

// ---------------------------------------------------------------------------------------------
// Sec. 5.2.2, eq. 33: the inertia square-root coordinates exist only for a flat inertia metric.
// The law refuses, naming the curvature, every shipped arm whose metric is curved (the 2-link
// arm, the PUMA, the Panda) and accepts the 1-DOF arm (a 1-D metric is always flat). A 2-link
// arm whose second link has its centre of mass on the elbow axis has a constant M, hence a flat
// metric: accepted, and it tracks a smooth reference on the plant. Tolerance: |e| < 1e-4 rad
// after 2 s (the same integrator bias as computed torque, 6.6e-5 rad at these gains and
// reference, test (2) above).
TEST(PaperClaims, InertiaSquareRootIsRefusedOnCurvedMetricsAndTracksOnAFlatOne) {
  for (const char* name : {"planar_2link", "puma560", "panda"}) {
    const model::RobotDescription robot = load_shipped(name);
    auto law = default_registry().create("inertia_square_root");
    ControlContext c{robot.model, robot.model, rigid_plant_options().dt, {}};
    const ConfigureResult r = law->configure(c, {});
    EXPECT_FALSE(r.ok) << name;
    EXPECT_NE(r.reason.find("curvature"), std::string::npos) << r.reason;
    std::cout << r.reason << "\n";
  }
  model::RobotDescription flat = load_shipped("planar_2link");
  Eigen::VectorXd p = model::parameters(flat.model);
  p.segment<3>(model::kParametersPerBody + 1).setZero();  // body 2: m c = 0, COM on the elbow
  flat.model = model::with_parameters(flat.model, p);
  auto law =
      configured("inertia_square_root", flat.model, flat.model, {{"kp", {kCtKp}}, {"kd", {kCtKd}}});
  ASSERT_TRUE(law->configured());
  plant::Plant plant(flat, rigid_plant_options());
  const auto reference = smooth_reference(Eigen::VectorXd::LinSpaced(2, 0.3, -0.2));
  plant.set_state(reference(0.0).q + Eigen::VectorXd::Constant(2, 0.05), reference(0.0).qd);
  const auto trace = run_closed_loop(plant, *law, reference, 4.0);
  EXPECT_TRUE(trace.always_certified());
  EXPECT_LT(trace.max_error_after(2.0), 1e-4);
  std::cout << "eq. 33 on a flat 2-link arm: max |e| after 2 s = " << trace.max_error_after(2.0)
            << " rad\n";
}

// ---------------------------------------------------------------------------------------------
// Sec. 5.2.1, h = g (resolved acceleration) on the PUMA: away from singularities it tracks a
// task-space reference (here the end-effector motion of the smooth joint reference, given as a
// TaskReference) with a certificate. Tolerance: the task error after 2 s (m and rad stacked)
// stays below 1.5 (kd/kp) (dt/2) max|w_r''|: the plant's semi-implicit integration bias of test
// (2) in task coordinates (the error loop's transfer from a position-rate forcing is at most
// kd/kp at the frequencies of this motion; 1.5 covers the stacked norm versus the per-joint
// analysis). At the wrist singularity (q5 = 0: joints 4 and 6 aligned) the damped
// least-squares inverse keeps the torque finite and the law says it has no certificate.
TEST(PaperClaims, ResolvedAccelerationTracksInTaskSpaceAndIsDampedAtTheWristSingularity) {
  const model::RobotDescription robot = load_shipped("puma560");
  const model::Model& m = robot.model;
  model::Data d(m);
  const Eigen::VectorXd centre = (Eigen::VectorXd(6) << 0.3, -0.5, 0.4, 0.2, 1.0, 0.1).finished();
  const auto joint_reference = smooth_reference(centre);
  // The task reference: g(q_r), J q_r', J q_r'' + J' q_r'.
  const testing::ReferenceAt task_reference = [&](double t) {
    Reference r = joint_reference(t);
    TaskReference w;
    w.pose = model::end_effector_pose(m, d, r.q);
    const Eigen::MatrixXd j = model::end_effector_jacobian(m, d, r.q);
    w.velocity = j * r.qd;
    w.acceleration = j * r.qdd + model::jacobian_dot_times_velocity(m, d, r.q, r.qd);
    r.task = w;
    return r;
  };
  auto law = configured("resolved_acceleration", m, m, {{"kp", {kCtKp}}, {"kd", {kCtKd}}});
  plant::Plant plant(robot, rigid_plant_options());
  plant.set_state(centre + Eigen::VectorXd::Constant(6, 0.02), joint_reference(0.0).qd);
  const auto trace = run_closed_loop(plant, *law, task_reference, 4.0);
  double task_error = 0.0, task_acceleration = 0.0;
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    task_acceleration =
        std::max(task_acceleration, task_reference(trace.t[k]).task->acceleration.norm());
    if (trace.t[k] < 2.0) continue;
    const Eigen::Isometry3d x = model::end_effector_pose(m, d, trace.q[k]);
    const Eigen::Isometry3d xr = task_reference(trace.t[k]).task->pose;
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = x.translation() - xr.translation();
    const Eigen::AngleAxisd aa(Eigen::Matrix3d(x.linear() * xr.linear().transpose()));
    e.tail<3>() = aa.angle() * aa.axis();
    task_error = std::max(task_error, e.norm());
  }
  const double bound = 1.5 * kCtKd / kCtKp * 0.5 * rigid_plant_options().dt * task_acceleration;
  std::cout << "resolved acceleration on the PUMA: max task error after 2 s = " << task_error
            << " (integrator bound " << bound << ")\n";
  EXPECT_TRUE(trace.always_certified()) << trace.lyapunov.front().reason;
  EXPECT_LT(task_error, bound);

  Eigen::VectorXd q_singular = centre;
  q_singular[4] = 0.0;
  const JointState x{0.0, q_singular, Eigen::VectorXd::Constant(6, 0.1)};
  Reference r = task_reference(0.0);
  law->activate(x, r);
  const Eigen::VectorXd tau = law->compute(x, r);
  EXPECT_TRUE(tau.allFinite());
  const LyapunovReport rep = law->lyapunov(x, r);
  EXPECT_FALSE(rep.certified);
  EXPECT_NE(rep.reason.find("singular"), std::string::npos) << rep.reason;
  std::cout << "at the wrist singularity: " << rep.reason << "; |tau| = " << tau.norm() << " N m\n";
}

}  // namespace
}  // namespace arm::controller
