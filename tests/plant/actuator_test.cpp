// The actuator layer against closed forms: DC motor (Koditschek (1987), eq. 17) with and without
// armature inductance, the flexible joint's two-inertia mode (eq. 18), stick-slip friction,
// saturation.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <cstdio>

#include "../model/test_support.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/plant/plant.hpp"

namespace arm::plant {
namespace {

using model::testing::load_shipped;

// Koditschek (1987)'s horizontal 1-DOF arm: its joint axis is vertical, so gravity exerts no
// torque.
model::RobotDescription pendulum() { return load_shipped("pendulum_1dof"); }

double link_inertia(const model::RobotDescription& r) {
  model::Data d(r.model);
  return model::mass_matrix(r.model, d, Eigen::VectorXd::Zero(1))(0, 0);
}

Input volts(double v) { return Input{InputMode::kVoltage, Eigen::VectorXd::Constant(1, v)}; }
Input torque(double t) { return Input{InputMode::kTorque, Eigen::VectorXd::Constant(1, t)}; }

PlantOptions motor_only() {
  PlantOptions o;
  o.flexible = false;
  o.friction = false;
  o.saturation = false;
  o.joint_limits = false;
  return o;
}

// Eq. 17 with L_a = 0: J w' = K_tau (v - K_b w) / R_a, so w(t) = (v / K_b)(1 - exp(-t / T)),
// T = J R_a / (K_tau K_b), J = J_m + J_link / N^2 on the motor side.
TEST(DcMotor, SpeedStepResponseMatchesTheFirstOrderClosedForm) {
  const auto r = pendulum();
  PlantOptions o = motor_only();
  o.inductance = false;
  Plant plant(r, o);
  const auto& m = *r.actuators[0].motor;
  const double n = r.actuators[0].gear_ratio;
  const double j = m.rotor_inertia + link_inertia(r) / (n * n);
  const double time_constant =
      j * m.armature_resistance / (m.torque_constant * m.back_emf_constant);
  const double v = 2.0, w_ss = v / m.back_emf_constant;
  double worst = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    plant.step(volts(v));
    const double t = k * o.dt;
    const double expect = w_ss * (1.0 - std::exp(-t / time_constant));
    worst = std::max(worst, std::abs(plant.truth().motor_qd[0] - expect));
  }
  // Semi-implicit Euler on a first-order lag errs by about dt / (2 T) of the step, 5e-4 here
  // (T ~ 1 s); 0.5 % of the final speed is ten times that and far below any wrong constant.
  EXPECT_LT(worst, 5e-3 * w_ss) << "T = " << time_constant;
}

// With inductance, x = [w, i]: J w' = K_tau i, L_a i' = v - R_a i - K_b w; x(t) = x_ss +
// exp(A t)(x0 - x_ss). The shipped motor's L_a / R_a is 1e-4 of its mechanical time constant,
// so the test raises L_a until the two are close and the response is truly second order.
TEST(DcMotor, WithInductanceTheStepResponseMatchesTheSecondOrderClosedForm) {
  auto r = pendulum();
  auto& m = *r.actuators[0].motor;
  const double n = r.actuators[0].gear_ratio;
  const double j = m.rotor_inertia + link_inertia(r) / (n * n);
  const double t_mech = j * m.armature_resistance / (m.torque_constant * m.back_emf_constant);
  // L/R = T_mech / 2: the poles are complex (T_mech / 4 would be the double, critically damped
  // pole, where exp(A t) is not diagonalisable), so the speed overshoots: truly second order.
  m.armature_inductance = 0.5 * t_mech * m.armature_resistance;
  PlantOptions o = motor_only();
  Plant plant(r, o);
  Eigen::Matrix2d a;
  a << 0.0, m.torque_constant / j, -m.back_emf_constant / m.armature_inductance,
      -m.armature_resistance / m.armature_inductance;
  const double v = 2.0;
  const Eigen::Vector2d x_ss(v / m.back_emf_constant, 0.0);
  Eigen::EigenSolver<Eigen::Matrix2d> eig(a);
  const Eigen::Matrix2cd vecs = eig.eigenvectors();
  const Eigen::Vector2cd c =
      vecs.inverse() * (Eigen::Vector2d::Zero() - x_ss).cast<std::complex<double>>();
  double worst_w = 0.0, worst_i = 0.0;
  double i_peak = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    plant.step(volts(v));
    const double t = k * o.dt;
    Eigen::Vector2cd e;
    e << std::exp(eig.eigenvalues()[0] * t) * c[0], std::exp(eig.eigenvalues()[1] * t) * c[1];
    const Eigen::Vector2d x = x_ss + (vecs * e).real();
    worst_w = std::max(worst_w, std::abs(plant.truth().motor_qd[0] - x[0]));
    worst_i = std::max(worst_i, std::abs(plant.truth().current[0] - x[1]));
    i_peak = std::max(i_peak, std::abs(x[1]));
  }
  // Same first-order integration error budget as above, for speed and for current.
  ASSERT_GT(std::abs(eig.eigenvalues()[0].imag()), 0.0);
  EXPECT_LT(worst_w, 5e-3 * x_ss[0]);
  EXPECT_LT(worst_i, 5e-3 * i_peak);
}

// Eq. 18, free of external torque: the relative mode of rotor and link oscillates at
// omega = sqrt(K_t (1 / J_m' + 1 / J_l)), with J_m' = N^2 J_m the rotor seen at the joint.
TEST(FlexibleJoint, OscillatesAtTheTwoInertiaFrequency) {
  auto r = pendulum();
  r.actuators[0].transmission->damping = 0.0;
  PlantOptions o = motor_only();
  o.flexible = true;
  o.dt = 1e-5;  // sample the ~500 Hz mode 200 times per period
  Plant plant(r, o);
  const double n = r.actuators[0].gear_ratio;
  const double k_t = r.actuators[0].transmission->stiffness;
  const double j_m = n * n * r.actuators[0].motor->rotor_inertia;
  const double omega = std::sqrt(k_t * (1.0 / j_m + 1.0 / link_inertia(r)));
  plant.step(torque(0.05));  // a short push on the rotor winds the spring
  std::vector<double> crossings;
  double previous = plant.truth().tau_measured[0];
  for (int k = 1; k < 4000; ++k) {
    plant.step(torque(0.0));
    const double now = plant.truth().tau_measured[0];
    if ((previous < 0.0) != (now < 0.0)) {
      crossings.push_back((k + previous / (previous - now)) * o.dt);  // linear interpolation
    }
    previous = now;
  }
  ASSERT_GE(crossings.size(), 10u);
  const double period =
      2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  EXPECT_NEAR(2.0 * M_PI / period, omega, 0.02 * omega);  // the 2 %
}

// At the plant's own dt the stiff transmissions of the 7-DOF arm stay stable in ONE step per dt:
// the plant integrates them with the trapezoidal rule (A-stable), so it needs no sub-steps (the
// explicit stepping it replaced needed 5 here, omega h <= 0.3).
TEST(FlexibleJoint, StiffTransmissionsStayBoundedAtOneMillisecond) {
  const auto r = load_shipped("panda");
  PlantOptions o;  // defaults: motors, inductance, flexible, friction, saturation, dt = 1 ms
  Plant plant(r, o);
  EXPECT_EQ(plant.substeps(), 1);
  model::Data d(r.model);
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(7);
  q0[3] = -1.5;
  plant.set_state(q0, Eigen::VectorXd::Zero(7));
  for (int k = 0; k < 2000; ++k) {
    const Eigen::VectorXd& q = plant.truth().q;
    plant.step(Input{InputMode::kTorque,
                     model::gravity(r.model, d, q) + 50.0 * (q0 - q) - 10.0 * plant.truth().qd});
  }
  ASSERT_TRUE(plant.truth().q.allFinite());
  // Held near q0 by the PD: gravity sag through the springs is ~0.01 rad (K_t 1e4 N m/rad).
  EXPECT_LT((plant.truth().q - q0).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_LT(plant.truth().qd.cwiseAbs().maxCoeff(), 0.05);
}

// The pendulum's rotor-against-arm mode with its stiffness (and so omega) chosen: rotor and arm of
// equal inertia, K_t = omega^2 J_l / 2, no damping.
model::RobotDescription two_inertia(double omega, double damping_ratio) {
  auto r = pendulum();
  const double j_l = link_inertia(r);
  r.actuators[0].motor->rotor_inertia = j_l;  // N = 1
  auto& t = *r.actuators[0].transmission;
  t.stiffness = omega * omega * j_l / 2.0;
  t.damping = 2.0 * damping_ratio * std::sqrt(t.stiffness * j_l / 2.0);
  return r;
}

// Zero crossings of the transmission torque over `steps` steps after a push: the mean angular
// frequency [rad/s], and the ratio of the last half-period's peak to the first's.
struct Oscillation {
  double omega = 0.0, amplitude_ratio = 0.0;
  double energy_after_push = 0.0, energy_at_end = 0.0;  // [J] mechanical_energy()
};

Oscillation measure_oscillation(Plant& plant, int steps) {
  plant.step(torque(0.05));
  plant.step(torque(0.0));
  const double energy_after_push = plant.mechanical_energy();
  std::vector<double> crossings;
  double previous = plant.truth().tau_measured[0], peak = 0.0, first_peak = 0.0, last_peak = 0.0;
  for (int k = 1; k < steps; ++k) {
    plant.step(torque(0.0));
    const double now = plant.truth().tau_measured[0];
    peak = std::max(peak, std::abs(now));
    if ((previous < 0.0) != (now < 0.0)) {
      crossings.push_back((k + previous / (previous - now)) * plant.dt());
      if (crossings.size() == 2) first_peak = peak;
      last_peak = peak;
      peak = 0.0;
    }
    previous = now;
  }
  Oscillation o;
  o.energy_after_push = energy_after_push;
  o.energy_at_end = plant.mechanical_energy();
  if (crossings.size() < 3) return o;
  const double period =
      2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  o.omega = 2.0 * M_PI / period;
  o.amplitude_ratio = last_peak / first_peak;
  return o;
}

// At the plant's dt (1 ms, one step) a transmission mode like the panda's lower ones (omega h =
// 0.24, ~38 Hz) oscillates at the two-inertia frequency within the 2 %: the trapezoidal
// rule's frequency error is (omega h)^2 / 12 = 0.5 % there, and it adds no numerical damping
// (amplitude kept over 2 s within 1 %).
TEST(FlexibleJoint, AtTheMillisecondStepAPandaLikeModeKeepsItsFrequencyAndAmplitude) {
  const double omega = 240.0;
  PlantOptions o = motor_only();
  o.flexible = true;
  Plant plant(two_inertia(omega, 0.0), o);
  ASSERT_EQ(plant.substeps(), 1);
  const Oscillation m = measure_oscillation(plant, 2000);
  std::printf("omega h 0.24: frequency %.4f of the two-inertia one, amplitude kept %.4f\n",
              m.omega / omega, m.amplitude_ratio);
  EXPECT_NEAR(m.omega, omega, 0.02 * omega);
  EXPECT_NEAR(m.amplitude_ratio, 1.0, 0.01);
}

// A mode near the step's Nyquist limit (omega h = 1.06, the panda's stiffest, ~170 Hz) is not
// resolved by a 1 kHz step; the trapezoidal rule keeps it stable and undamped and
// shifts it exactly as its theory says, to (2 / h) atan(omega h / 2) (the bilinear map; Hairer
// and Wanner, Solving ODEs II, IV.3), 8 % low here. Sub-steps (plant.substeps) resolve it.
TEST(FlexibleJoint, AModeNearNyquistIsWarpedAsTheTrapezoidalRulePredicts) {
  const double omega = 1056.0;
  PlantOptions o = motor_only();
  o.flexible = true;
  Plant plant(two_inertia(omega, 0.0), o);
  const Oscillation m = measure_oscillation(plant, 2000);
  const double warped = 2.0 / o.dt * std::atan(omega * o.dt / 2.0);
  // Undamped: the energy of the motion (less the constant gravity potential; the arm turns about
  // a vertical axis) is conserved; sampled peaks are no measure at 6 samples per period.
  const auto r = two_inertia(omega, 0.0);
  model::Data d(r.model);
  const double potential = model::potential_energy(r.model, d, Eigen::VectorXd::Zero(1));
  const double motion = m.energy_after_push - potential;
  std::printf(
      "omega h 1.06: frequency %.4f of the two-inertia one (predicted %.4f), energy kept %.12f\n",
      m.omega / omega, warped / omega, (m.energy_at_end - potential) / motion);
  EXPECT_NEAR(m.omega, warped, 0.01 * warped);
  EXPECT_NEAR(m.energy_at_end, m.energy_after_push, 1e-9 * motion);
  PlantOptions sub = o;
  sub.substeps = 4;  // omega h = 0.26: within 2 % again
  Plant fine(two_inertia(omega, 0.0), sub);
  EXPECT_NEAR(measure_oscillation(fine, 2000).omega, omega, 0.02 * omega);
}

// Stability far beyond the explicit limit (omega h = 2): K_t 1e4 times the shipped pendulum's,
// omega h ~ 300 at 1 ms. With the amplifier commanding zero torque the two-inertia system is free:
// undamped, the trapezoidal rule conserves its energy exactly (to round-off: it is the implicit
// midpoint rule on the relative mode, and the transmission impulse leaves the momentum unchanged);
// damped, the energy never rises.
TEST(FlexibleJoint, AStiffSpringIsStableAndConservesEnergyFarBeyondTheExplicitLimit) {
  for (const double zeta : {0.0, 0.05}) {
    auto r = pendulum();
    auto& t = *r.actuators[0].transmission;
    t.stiffness *= 1e4;
    const double j_m = r.actuators[0].motor->rotor_inertia;
    t.damping = 2.0 * zeta * std::sqrt(t.stiffness * j_m);
    PlantOptions o = motor_only();
    o.flexible = true;
    Plant plant(r, o);
    ASSERT_EQ(plant.substeps(), 1);
    const double omega = std::sqrt(t.stiffness * (1.0 / j_m + 1.0 / link_inertia(r)));
    ASSERT_GT(omega * o.dt, 100.0);
    plant.step(torque(0.05));  // winds the spring; from here on the system is free
    // The energy of the motion: mechanical energy less the (constant) gravity potential.
    model::Data d(r.model);
    const auto motion_energy = [&] {
      return plant.mechanical_energy() - model::potential_energy(r.model, d, plant.truth().q);
    };
    const double e0 = motion_energy();
    ASSERT_GT(e0, 0.0);
    double previous = e0, worst = 0.0, largest_rise = 0.0;
    for (int k = 0; k < 10000; ++k) {
      plant.step(torque(0.0));
      ASSERT_TRUE(plant.truth().q.allFinite() && plant.truth().motor_q.allFinite());
      const double e = motion_energy();
      worst = std::max(worst, std::abs(e - e0));
      largest_rise = std::max(largest_rise, e - previous);
      previous = e;
    }
    std::printf(
        "zeta %g: omega h %.0f, energy error max %.2e, largest rise in a step %.2e (of E0)\n", zeta,
        omega * o.dt, worst / e0, largest_rise / e0);
    // Round-off only: the gravity potential subtracted above is ~1e3 times the motion energy,
    // so a step's energy carries ~1e-13 relative noise; a rise from the integrator would grow.
    EXPECT_LT(largest_rise, 1e-10 * e0) << "zeta " << zeta;
    if (zeta == 0.0) {
      EXPECT_LT(worst, 1e-9 * e0);
    } else {
      // The physical damping drains the relative mode; rotor and arm turning together keep
      // theirs: E -> P^2 / (2 (J_l + J_m)) with P their (conserved) momentum.
      const double j_l = link_inertia(r);
      const double momentum = j_l * plant.truth().qd[0] + j_m * plant.truth().motor_qd[0];
      const double common = momentum * momentum / (2.0 * (j_l + j_m));
      EXPECT_LT(previous - common, 1e-3 * (e0 - common));
      EXPECT_GT(previous - common, -1e-9 * e0);
    }
  }
}

PlantOptions friction_only() {
  PlantOptions o;
  o.motors = false;
  o.saturation = false;
  o.joint_limits = false;
  return o;
}

TEST(Friction, BelowBreakawayTheJointStaysStuck) {
  const auto r = pendulum();
  Plant plant(r, friction_only());
  const double stiction = r.actuators[0].friction->stiction;
  for (int k = 0; k < 500; ++k) plant.step(torque(0.9 * stiction));
  // Stuck is exact in a velocity-level friction constraint: the solver finds the impulse that
  // keeps q' = 0 as long as it is within the bound. 1e-12 rad allows only round-off.
  EXPECT_LT(std::abs(plant.truth().q[0]), 1e-12);
  EXPECT_LT(std::abs(plant.truth().qd[0]), 1e-12);
}

TEST(Friction, AboveBreakawayTheJointSlidesAgainstCoulombFriction) {
  const auto r = pendulum();
  Plant plant(r, friction_only());
  const auto& f = *r.actuators[0].friction;
  const double push = 1.2 * f.stiction;
  for (int k = 0; k < 500; ++k) plant.step(torque(push));
  EXPECT_GT(plant.truth().q[0], 1e-3);
  // Sliding at speed v > 10 v_s, friction is Coulomb + viscous: acceleration follows.
  const double v = plant.truth().qd[0];
  ASSERT_GT(v, 10 * f.stribeck_velocity);
  const double before = v;
  plant.step(torque(push));
  const double accel = (plant.truth().qd[0] - before) / 1e-3;
  const double expect = (push - f.coulomb_positive - f.viscous * v) / link_inertia(r);
  EXPECT_NEAR(accel, expect,
              0.02 * std::abs(expect));  // Stribeck tail exp(-100) and dt-order terms
}

// Friction with the motor layer: the friction row sees the link through the transmission
// (the rows eliminated: for a rigid gear the joint inertia is J_l + N^2 J_m).
TEST(Friction, WithARigidGearTheJointSticksBelowBreakawayAndSlidesWithTheRotorAbove) {
  const auto r = pendulum();
  PlantOptions o = motor_only();
  o.friction = true;
  Plant plant(r, o);
  const auto& f = *r.actuators[0].friction;
  for (int k = 0; k < 500; ++k) plant.step(torque(0.9 * f.stiction));
  EXPECT_LT(std::abs(plant.truth().q[0]), 1e-12);
  EXPECT_LT(std::abs(plant.truth().motor_qd[0]), 1e-12);
  const double push = 1.2 * f.stiction;
  for (int k = 0; k < 500; ++k) plant.step(torque(push));
  const double v = plant.truth().qd[0];
  ASSERT_GT(v, 10 * f.stribeck_velocity);
  plant.step(torque(push));
  const double accel = (plant.truth().qd[0] - v) / o.dt;
  const double n = r.actuators[0].gear_ratio;
  const double inertia = link_inertia(r) + n * n * r.actuators[0].motor->rotor_inertia;
  const double expect = (push - f.coulomb_positive - f.viscous * v) / inertia;
  EXPECT_NEAR(accel, expect, 0.02 * std::abs(expect));
}

// A flexible joint with a stuck link: the rotor winds the spring up to the commanded torque
// while the link does not move at all (the spring torque stays below breakaway: the command is
// 0.45 F_s, the spring's overshoot at most twice that).
TEST(Friction, AFlexibleJointsLinkStaysStuckWhileTheRotorWindsTheSpring) {
  const auto r = pendulum();
  PlantOptions o = motor_only();
  o.flexible = true;
  o.friction = true;
  Plant plant(r, o);
  const double command = 0.45 * r.actuators[0].friction->stiction;
  for (int k = 0; k < 500; ++k) plant.step(torque(command));
  EXPECT_LT(std::abs(plant.truth().q[0]), 1e-12);
  EXPECT_LT(std::abs(plant.truth().qd[0]), 1e-12);
  EXPECT_GT(plant.truth().motor_q[0], 0.0);
  EXPECT_NEAR(plant.truth().tau_measured[0], command, 0.01 * command);
}

// Coupled stick-slip on the 7-DOF arm (no motors, no gravity): a wrist torque below its
// breakaway moves nothing; above it, the wrist slides while every other joint stays stuck, so
// the wrist accelerates with the inertia M_77 of the arm locked above it (not 1 / (M^-1)_77):
// the friction rows are solved together, not joint by joint.
TEST(Friction, OnTheSevenDofArmTheRowsStickAndSlipTogether) {
  const auto r = load_shipped("panda");
  PlantOptions o = friction_only();
  o.gravity = false;
  Plant plant(r, o);
  Eigen::VectorXd q0(7);
  q0 << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  plant.set_state(q0, Eigen::VectorXd::Zero(7));
  const auto& f = *r.actuators[6].friction;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
  tau[6] = 0.9 * f.stiction;
  for (int k = 0; k < 300; ++k) plant.step(Input{InputMode::kTorque, tau});
  EXPECT_LT((plant.truth().q - q0).cwiseAbs().maxCoeff(), 1e-12);
  tau[6] = 1.5 * f.stiction;
  for (int k = 0; k < 30; ++k) plant.step(Input{InputMode::kTorque, tau});
  const double v = plant.truth().qd[6];
  ASSERT_GT(v, 2.0 * f.stribeck_velocity);
  plant.step(Input{InputMode::kTorque, tau});
  EXPECT_LT(plant.truth().qd.head(6).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((plant.truth().q - q0).head(6).cwiseAbs().maxCoeff(), 1e-12);
  model::Data d(r.model);
  const double m77 = model::mass_matrix(r.model, d, plant.truth().q)(6, 6);
  const double accel = (plant.truth().qd[6] - v) / o.dt;
  const double stribeck = std::exp(-(v / f.stribeck_velocity) * (v / f.stribeck_velocity));
  const double friction =
      f.coulomb_positive +
      (std::max(f.stiction, f.coulomb_positive) - f.coulomb_positive) * stribeck;
  EXPECT_NEAR(accel, (tau[6] - friction) / m77, 0.01 * std::abs((tau[6] - friction) / m77));
}

TEST(Saturation, OutOfRangeTorqueIsClampedAndFlagged) {
  const auto r = pendulum();
  PlantOptions o = friction_only();
  o.saturation = true;
  Plant plant(r, o);
  const double limit = *r.actuators[0].limits.torque;
  plant.step(torque(-10.0 * limit));
  EXPECT_DOUBLE_EQ(plant.truth().tau_applied[0], -limit);
  EXPECT_TRUE(plant.truth().joint_flags[0] & joint_flag::kTorqueSaturated);
  plant.step(torque(0.5 * limit));
  EXPECT_FALSE(plant.truth().joint_flags[0] & joint_flag::kTorqueSaturated);
}

TEST(Saturation, OutOfRangeVoltageIsClampedAndFlagged) {
  const auto r = pendulum();
  PlantOptions o;
  o.flexible = false;
  Plant plant(r, o);
  const double limit = *r.actuators[0].limits.voltage;
  plant.step(volts(100.0));
  EXPECT_DOUBLE_EQ(plant.truth().voltage_applied[0], limit);
  EXPECT_TRUE(plant.truth().joint_flags[0] & joint_flag::kVoltageSaturated);
  EXPECT_LE(std::abs(plant.truth().current[0]), *r.actuators[0].limits.current);
}

// A rigid geared joint: the gear constraint keeps r = N q, and the transmission carries the
// motor torque times N, so a command equal to gravity holds the arm still and measures it.
TEST(RigidTransmission, HoldsGravityAndMeasuresTheTransmittedTorque) {
  const auto r = load_shipped("planar_2link");
  PlantOptions o;
  o.flexible = false;
  o.friction = false;
  Plant plant(r, o);
  model::Data d(r.model);
  const Eigen::Vector2d q0(0.4, -0.6);
  plant.set_state(q0, Eigen::Vector2d::Zero());
  const Eigen::VectorXd k = model::gravity(r.model, d, q0);
  for (int s = 0; s < 1000; ++s) plant.step(Input{InputMode::kTorque, k});
  // In exact equilibrium from the start; the solver's residual leaves only round-off drift.
  EXPECT_LT((plant.truth().q - q0).norm(), 1e-6);
  EXPECT_LT((plant.truth().tau_measured - k).norm(), 1e-6 * k.norm());
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(plant.truth().motor_q[i], r.actuators[i].gear_ratio * plant.truth().q[i], 1e-6);
  }
}

TEST(Lockstep, TheSameCommandSequenceGivesBitIdenticalStates) {
  const auto r = load_shipped("panda");
  Plant a(r, PlantOptions{}), b(r, PlantOptions{});
  for (int k = 0; k < 300; ++k) {
    Eigen::VectorXd tau(7);
    for (int i = 0; i < 7; ++i) tau[i] = std::sin(0.01 * k + i);
    a.step(Input{InputMode::kTorque, tau});
    b.step(Input{InputMode::kTorque, tau});
    ASSERT_EQ(a.measurement().q, b.measurement().q) << "step " << k;
    ASSERT_EQ(a.measurement().qd, b.measurement().qd);
    ASSERT_EQ(a.measurement().tau_measured, b.measurement().tau_measured);
  }
}

// The same with every row of the joint-space solve in play: a joint pressed into its stop,
// joints sticking and slipping (small torques about breakaway), the transmissions winding.
TEST(Lockstep, WithStopsAndStictionTheStatesAreBitIdenticalToo) {
  const auto r = load_shipped("panda");
  Plant a(r, PlantOptions{}), b(r, PlantOptions{});
  model::Data d(r.model);
  Eigen::VectorXd q0(7);
  q0 << 0.0, -0.785, 0.0, -0.2, 0.0, 1.571, 0.785;
  a.set_state(q0, Eigen::VectorXd::Zero(7));
  b.set_state(q0, Eigen::VectorXd::Zero(7));
  int stopped = 0;
  for (int k = 0; k < 500; ++k) {
    Eigen::VectorXd tau = model::gravity(r.model, d, a.truth().q);
    for (int i = 0; i < 7; ++i) tau[i] += 0.5 * std::sin(0.02 * k + i);
    tau[3] += 8.0;  // into joint 4's upper stop
    a.step(Input{InputMode::kTorque, tau});
    b.step(Input{InputMode::kTorque, tau});
    ASSERT_EQ(a.truth().q, b.truth().q) << "step " << k;
    ASSERT_EQ(a.truth().qd, b.truth().qd);
    ASSERT_EQ(a.truth().motor_q, b.truth().motor_q);
    ASSERT_EQ(a.truth().tau_measured, b.truth().tau_measured);
    ASSERT_EQ(a.truth().joint_flags, b.truth().joint_flags);
    if (a.truth().joint_flags[3] & joint_flag::kAtUpperLimit) ++stopped;
  }
  // The link hits the stop at ~1.5 rad/s and stops dead, but its rotor winds the spring and
  // throws it back off (a flexible joint against a rigid stop): on the stop for parts of the run.
  EXPECT_GT(stopped, 20) << "joint 4 was on its stop for part of the run";
}

}  // namespace
}  // namespace arm::plant
