// The Bullet plant against the model library and closed forms: the rigid arm and the flexible-joint
// arm of eq. 18 against RK4 references, and the hard stops.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "../model/test_support.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/parameters.hpp"
#include "arm/plant/plant.hpp"

namespace arm::plant {
namespace {

using model::testing::load_shipped;

PlantOptions rigid_body_only() {
  PlantOptions o;
  o.motors = false;
  o.friction = false;
  o.saturation = false;
  return o;
}

Eigen::VectorXd mid_range(const model::Model& m) {
  Eigen::VectorXd q(m.dof());
  for (int i = 0; i < m.dof(); ++i) {
    const auto& j = m.bodies[i].joint;
    q[i] = 0.5 * (std::max(j.lower, -1.0) + std::min(j.upper, 1.0)) + 0.2;
  }
  return q;
}

// A falling arm is chaotic: two integrators part exponentially, whatever their accuracy. So
// both sides get the same feedback law, gravity held plus a PD pull towards a moving reference
// well inside the joint limits; the motion is then smooth and bounded and the two trajectories
// differ only by integration error.
Eigen::VectorXd torque_at(const model::Model& m, model::Data& d, const Eigen::VectorXd& centre,
                          double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  Eigen::VectorXd ref(m.dof());
  for (int i = 0; i < m.dof(); ++i) ref[i] = centre[i] + 0.3 * std::sin(2.0 * t + i);
  return model::gravity(m, d, q) + 20.0 * (ref - q) - 4.0 * qd;
}

// Worst joint-position difference over 2 s between the plant at step dt and RK4 at dt / 10.
double max_deviation_from_rk4(const std::string& robot, double dt) {
  const auto desc = load_shipped(robot);
  PlantOptions o = rigid_body_only();
  o.dt = dt;
  Plant plant(desc, o);
  const model::Model& m = desc.model;
  model::Data d(m);
  const Eigen::VectorXd centre = mid_range(m);
  Eigen::VectorXd q = centre, qd = Eigen::VectorXd::Zero(m.dof());
  plant.set_state(q, qd);
  double worst = 0.0;
  const int steps = static_cast<int>(std::lround(2.0 / dt));
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    plant.step(
        Input{InputMode::kTorque, torque_at(m, d, centre, t, plant.truth().q, plant.truth().qd)});
    // The law is held over each plant step (zero-order hold), as the plant holds a command.
    const Eigen::VectorXd tau = torque_at(m, d, centre, t, q, qd);
    for (int s = 0; s < 10; ++s) model::testing::rk4_step(m, d, q, qd, tau, dt / 10);
    worst = std::max(worst, (plant.truth().q - q).cwiseAbs().maxCoeff());
  }
  return worst;
}

// Bullet integrates with semi-implicit Euler, first order in dt; RK4 at dt / 10 is exact by
// comparison. So the difference must be small at 1 ms (the arm swings through about a radian
// under gravity: 1e-2 rad bounds first-order error of that motion) AND shrink in proportion to
// dt: halving dt must at least nearly halve it (ratio < 0.6). A modelling difference (a wrong
// frame, inertia or sign) would not shrink with dt.
class BulletVersusModel : public ::testing::TestWithParam<std::string> {};

TEST_P(BulletVersusModel, MatchesRk4OfEquation15AndConvergesAtFirstOrder) {
  const double coarse = max_deviation_from_rk4(GetParam(), 1e-3);
  const double fine = max_deviation_from_rk4(GetParam(), 5e-4);
  EXPECT_LT(coarse, 1e-2);
  EXPECT_LT(fine, 0.6 * coarse) << "coarse " << coarse << " fine " << fine;
  RecordProperty("deviation_1ms_rad", std::to_string(coarse));
}

INSTANTIATE_TEST_SUITE_P(Arms, BulletVersusModel, ::testing::Values("planar_2link", "panda"),
                         model::testing::RobotName());

// ---------------------------------------------------------------------------------------------
// The flexible-joint arm of eq. 18 (Koditschek (1987)'s model, Spong's reduced model: rotors with
// diagonal inertia, no gyroscopic coupling between rotor and link) against an RK4 integration of
// it.
//   link:   M(q) q'' + B(q, q') q' + k(q) = tau_s
//   rotor:  J_r w' = tau - tau_s    (joint side: theta = r / N, w = r' / N, J_r = N^2 J_m)
//   tau_s = K_t (theta - q) + B_t (w - q')
// The plant runs in torque mode with its ideal current amplifier: while no limit saturates
// (checked), the rotor torque is the command exactly, so eq. 18 with tau as input is the whole
// model (the electrical lag does not enter; the inductance tests cover it).

struct FlexibleState {
  Eigen::VectorXd q, v, theta, w;
};

FlexibleState flexible_rate(const model::RobotDescription& r, model::Data& d,
                            const FlexibleState& x, const Eigen::VectorXd& tau) {
  const int n = r.model.dof();
  Eigen::VectorXd tau_s(n), rotor_accel(n);
  for (int i = 0; i < n; ++i) {
    const auto& t = *r.actuators[i].transmission;
    tau_s[i] = t.stiffness * (x.theta[i] - x.q[i]) + t.damping * (x.w[i] - x.v[i]);
    const double jr =
        r.actuators[i].gear_ratio * r.actuators[i].gear_ratio * r.actuators[i].motor->rotor_inertia;
    rotor_accel[i] = (tau[i] - tau_s[i]) / jr;
  }
  return {x.v, model::forward_dynamics(r.model, d, x.q, x.v, tau_s), x.w, rotor_accel};
}

FlexibleState axpy(const FlexibleState& x, double a, const FlexibleState& k) {
  return {x.q + a * k.q, x.v + a * k.v, x.theta + a * k.theta, x.w + a * k.w};
}

void rk4_flexible(const model::RobotDescription& r, model::Data& d, FlexibleState& x,
                  const Eigen::VectorXd& tau, double h) {
  const FlexibleState k1 = flexible_rate(r, d, x, tau);
  const FlexibleState k2 = flexible_rate(r, d, axpy(x, 0.5 * h, k1), tau);
  const FlexibleState k3 = flexible_rate(r, d, axpy(x, 0.5 * h, k2), tau);
  const FlexibleState k4 = flexible_rate(r, d, axpy(x, h, k3), tau);
  x.q += h / 6.0 * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
  x.v += h / 6.0 * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v);
  x.theta += h / 6.0 * (k1.theta + 2.0 * k2.theta + 2.0 * k3.theta + k4.theta);
  x.w += h / 6.0 * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w);
}

// Worst link-position difference over 2 s between the plant (motors, flexible transmissions,
// saturation and stops on, friction off) at step dt and RK4 of eq. 18 at dt / 20. The panda's
// stiffest transmission mode is ~190 Hz (omega ~1200 rad/s): omega dt / 20 <= 0.06, where RK4's
// error is ~1e-7 of the mode's, so the reference is exact by comparison.
double max_flexible_deviation(double dt, double* worst_rotor) {
  const auto desc = load_shipped("panda");
  PlantOptions o;
  o.friction = false;
  o.dt = dt;
  Plant plant(desc, o);
  EXPECT_EQ(plant.substeps(), 1);
  const model::Model& m = desc.model;
  model::Data d(m);
  const Eigen::VectorXd centre = mid_range(m);
  FlexibleState x{centre, Eigen::VectorXd::Zero(m.dof()), centre, Eigen::VectorXd::Zero(m.dof())};
  plant.set_state(x.q, x.v);
  double worst = 0.0;
  *worst_rotor = 0.0;
  int flags = 0;
  const int steps = static_cast<int>(std::lround(2.0 / dt));
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    plant.step(
        Input{InputMode::kTorque, torque_at(m, d, centre, t, plant.truth().q, plant.truth().qd)});
    const Eigen::VectorXd tau = torque_at(m, d, centre, t, x.q, x.v);
    for (int s = 0; s < 20; ++s) rk4_flexible(desc, d, x, tau, dt / 20);
    worst = std::max(worst, (plant.truth().q - x.q).cwiseAbs().maxCoeff());
    for (int i = 0; i < m.dof(); ++i) {
      const double theta = plant.truth().motor_q[i] / desc.actuators[i].gear_ratio;
      *worst_rotor = std::max(*worst_rotor, std::abs(theta - x.theta[i]));
      flags |= plant.truth().joint_flags[i];
    }
  }
  EXPECT_EQ(flags, 0) << "a limit saturated or a stop was hit: the reference would not apply";
  return worst;
}

// The plant steps the transmissions with the trapezoidal rule in one step per dt (no
// sub-steps), the links with Bullet's semi-implicit Euler: first order overall. Same criteria
// as the rigid arm above: within 1e-2 rad at 1 ms, and halving dt must nearly halve the gap
// (ratio < 0.6); a wrong spring sign, rotor inertia or gear reflection would not shrink.
TEST(FlexibleArmVersusModel, MatchesRk4OfEquation18AtOneStepPerMillisecond) {
  double rotor_coarse = 0.0, rotor_fine = 0.0;
  const double coarse = max_flexible_deviation(1e-3, &rotor_coarse);
  const double fine = max_flexible_deviation(5e-4, &rotor_fine);
  EXPECT_LT(coarse, 1e-2);
  EXPECT_LT(fine, 0.6 * coarse) << "coarse " << coarse << " fine " << fine;
  EXPECT_LT(rotor_coarse, 1e-2);
  EXPECT_LT(rotor_fine, 0.6 * rotor_coarse);
  RecordProperty("deviation_1ms_rad", std::to_string(coarse));
  std::printf(
      "flexible panda vs RK4 of eq. 18: links %.3g rad at 1 ms, %.3g at 0.5 ms; rotors %.3g, "
      "%.3g\n",
      coarse, fine, rotor_coarse, rotor_fine);
}

// ---------------------------------------------------------------------------------------------
// Hard stops: a joint driven into its limit stops on it (never past it), is flagged while
// pressed against it, and leaves it when the torque reverses.

// Panda joint 4 (limits [-3.0718, -0.0698] rad) driven up into its upper stop.
void drive_into_the_stop(const PlantOptions& o, double push) {
  const auto r = load_shipped("panda");
  Plant plant(r, o);
  model::Data d(r.model);
  Eigen::VectorXd q0(7);
  q0 << 0.0, -0.785, 0.0, -0.5, 0.0, 1.571, 0.785;
  plant.set_state(q0, Eigen::VectorXd::Zero(7));
  const double upper = r.model.bodies[3].joint.upper;
  const auto command = [&](double tau4) {
    // Every other joint held by a PD about q0 (gravity held too, when on); joint 4 pushed.
    const Eigen::VectorXd& q = plant.truth().q;
    Eigen::VectorXd tau = 100.0 * (q0 - q) - 10.0 * plant.truth().qd;
    if (o.gravity) tau += model::gravity(r.model, d, q);
    tau[3] = tau4 + (o.gravity ? model::gravity(r.model, d, q)[3] : 0.0);
    return Input{InputMode::kTorque, tau};
  };
  double peak_speed = 0.0;
  bool reached = false;
  for (int k = 0; k < 1000; ++k) {
    plant.step(command(push));
    const double q4 = plant.truth().q[3];
    ASSERT_LE(q4, upper + 1e-9) << "step " << k << ": the stop was passed";
    peak_speed = std::max(peak_speed, plant.truth().qd[3]);
    if (q4 >= upper - 1e-9) reached = true;
  }
  ASSERT_TRUE(reached);
  EXPECT_GT(peak_speed, 0.5) << "the joint hit the stop at speed, not by creeping";
  // Resting on the stop: on it, still, flagged (an inelastic stop: no bounce).
  EXPECT_NEAR(plant.truth().q[3], upper, 1e-9);
  EXPECT_LT(std::abs(plant.truth().qd[3]), 1e-6);
  EXPECT_TRUE(plant.truth().joint_flags[3] & joint_flag::kAtUpperLimit);
  EXPECT_FALSE(plant.truth().joint_flags[3] & joint_flag::kAtLowerLimit);
  for (int k = 0; k < 300; ++k) plant.step(command(-push));
  EXPECT_LT(plant.truth().q[3], upper - 0.05) << "the torque reversed: the joint leaves the stop";
  EXPECT_FALSE(plant.truth().joint_flags[3] & joint_flag::kAtUpperLimit);
}

TEST(HardStop, ARigidArmStopsOnTheLimitAndLeavesIt) {
  PlantOptions o;
  o.motors = false;
  o.friction = false;
  o.gravity = false;
  drive_into_the_stop(o, 5.0);
}

// The defaults: the stop has to arrest the link through its flexible transmission while the
// rotor keeps winding the spring, with friction on.
TEST(HardStop, TheDefaultPlantStopsOnTheLimitAndLeavesIt) {
  drive_into_the_stop(PlantOptions{}, 10.0);
}

TEST(HardStop, ARigidGearArrestsTheRotorWithTheLink) {
  PlantOptions o;
  o.flexible = false;
  drive_into_the_stop(o, 10.0);
}

TEST(HardStop, AJointSetPastItsLimitIsPushedBackToIt) {
  const auto r = load_shipped("panda");
  PlantOptions o;
  o.motors = false;
  o.friction = false;
  o.gravity = false;
  Plant plant(r, o);
  Eigen::VectorXd q0 = mid_range(r.model);
  const double upper = r.model.bodies[3].joint.upper;
  q0[3] = upper + 0.01;
  plant.set_state(q0, Eigen::VectorXd::Zero(7));
  double previous = q0[3];
  for (int k = 0; k < 100; ++k) {
    plant.step(Input{InputMode::kTorque, Eigen::VectorXd::Zero(7)});
    ASSERT_LT(plant.truth().q[3], previous + 1e-12) << "the overlap never grows";
    previous = plant.truth().q[3];
  }
  EXPECT_LT(plant.truth().q[3], upper + 1e-6);
}

// A runtime payload (Plant::set_payload rebuilds the multibody from model::with_point_mass). From
// rest, Bullet's first velocity half-step is exact: q'(h) = h M(q)^-1 (tau - k(q)) at the start
// q, so q'(h) / h is the forward dynamics at q and is compared with the model library's for the
// loaded model. Tolerance 1e-7 relative: Bullet's tree (its CRBA and Newton-Euler pass, solved on
// the plant's Cholesky factor) and the model library agree to round-off (~1e-12; see
// FreeStepVersusModel below); the unloaded model must be off by more than 1 %
// (so the check tells a payload that was not applied). The COM is off the principal axes of the
// last body so that the rebuilt link frame is rotated, not only shifted.
class PayloadVersusModel : public ::testing::TestWithParam<std::string> {};

TEST_P(PayloadVersusModel, FirstStepAccelerationMatchesWithPointMass) {
  const model::RobotDescription robot = load_shipped(GetParam());
  Plant plant(robot, rigid_body_only());
  const int n = plant.dof();
  const Eigen::VectorXd q = mid_range(robot.model);
  const Eigen::Vector3d com(0.05, 0.02, 0.1);
  const double mass = 1.5;
  plant.set_state(q, Eigen::VectorXd::Zero(n));
  plant.set_payload(mass, com);
  EXPECT_EQ(plant.payload().mass, mass);
  EXPECT_EQ(plant.truth().q, q);  // the state is kept through the rebuild
  const model::Model loaded = model::with_point_mass(robot.model, n - 1, mass, com);
  model::Data d(loaded);
  const Eigen::VectorXd tau = Eigen::VectorXd::Constant(n, 0.3);
  const Eigen::VectorXd expected =
      model::forward_dynamics(loaded, d, q, Eigen::VectorXd::Zero(n), tau);
  const Eigen::VectorXd unloaded =
      model::forward_dynamics(robot.model, d, q, Eigen::VectorXd::Zero(n), tau);
  plant.step({InputMode::kTorque, tau});
  const Eigen::VectorXd measured = plant.truth().qd / plant.dt();
  EXPECT_LT((measured - expected).norm(), 1e-7 * expected.norm())
      << "measured " << measured.transpose() << "\nexpected " << expected.transpose();
  EXPECT_GT((unloaded - expected).norm(), 1e-2 * expected.norm());

  // Gravity: holding k(q) of the loaded model keeps the arm at rest (|q'(h)| is h times the
  // acceleration error; tolerance 1e-9 rad/s, round-off times h).
  plant.set_state(q, Eigen::VectorXd::Zero(n));
  plant.step({InputMode::kTorque, model::gravity(loaded, d, q)});
  EXPECT_LT(plant.truth().qd.norm(), 1e-9);
  EXPECT_EQ(plant.model().bodies.back().inertial.mass, loaded.bodies.back().inertial.mass);

  // Mass 0 restores the robot file's arm.
  plant.set_payload(0.0, Eigen::Vector3d::Zero());
  plant.set_state(q, Eigen::VectorXd::Zero(n));
  plant.step({InputMode::kTorque, model::gravity(robot.model, d, q)});
  EXPECT_LT(plant.truth().qd.norm(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Shipped, PayloadVersusModel,
                         ::testing::Values("planar_2link", "panda", "puma560"));

// ---------------------------------------------------------------------------------------------
// The velocity half of the plant's step: Bullet's tree gives M(q) and the bias forces
// B(q, q') q' + k(q), and the one Cholesky factor of K = M + (E + R)^-1 gives the links' new
// speed (plant.cpp's file comment). Without friction, stops and saturation, one step from (q, q')
// with the rotors turning with the links is then q'+ = q' + h (M + J)^-1 (tau - B q' - k), J = 0
// without motors and diag(N^2 J_m) with rigid gears (torque mode: the ideal current amplifier puts
// the command on the rotor exactly). Checked against the model library's CRBA and RNEA at random
// states with speeds up to 3 rad/s (velocity products of the order of gravity's torques).
//
// Tolerance 1e-11 relative on (q'+ - q') / h. The plant's q'+ is q' plus a change of only h q'',
// so it carries the rounding of q' (~3e-16 rad/s at 3 rad/s), ~3e-13 rad/s^2 once divided by h,
// against accelerations of 1 to 100 rad/s^2; the rest is the rounding of two different dynamics
// codes amplified by M's condition number, bounded like the mass matrix test's inverse (1e-11,
// tests/plant/bullet_tree_dynamics_test.cpp). The worst of the 600 states is 4.0e-14 (2-link, no
// motors). A missing velocity-product, gravity or rotor term is off by 1e-3 or more.
constexpr double kStepTolerance = 1e-11;

class FreeStepVersusModel : public ::testing::TestWithParam<std::string> {};

double worst_first_step_error(const model::RobotDescription& robot, const PlantOptions& o,
                              bool rotors, std::uint32_t seed) {
  Plant plant(robot, o);
  const model::Model& m = robot.model;
  model::Data d(m);
  const int n = m.dof();
  Eigen::VectorXd armature = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n && rotors; ++i) {
    const double gear = robot.actuators[i].gear_ratio;
    armature[i] = gear * gear * robot.actuators[i].motor->rotor_inertia;
  }
  std::mt19937 rng(seed);
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd q = model::testing::random_configuration(m, rng);
    const Eigen::VectorXd qd = model::testing::random_vector(n, 3.0, rng);
    const Eigen::VectorXd tau = model::testing::random_vector(n, 10.0, rng);
    plant.set_state(q, qd);
    plant.step({InputMode::kTorque, tau});
    const Eigen::VectorXd measured = (plant.truth().qd - qd) / plant.dt();
    Eigen::MatrixXd k_matrix = model::mass_matrix(m, d, q);
    k_matrix.diagonal() += armature;
    const Eigen::VectorXd bias = model::inverse_dynamics(m, d, q, qd, Eigen::VectorXd::Zero(n));
    const Eigen::VectorXd expected = k_matrix.llt().solve(tau - bias);
    const double error = (measured - expected).norm() / expected.norm();
    EXPECT_LT(error, kStepTolerance) << "state " << k << "\nmeasured " << measured.transpose()
                                     << "\nexpected " << expected.transpose();
    worst = std::max(worst, error);
  }
  return worst;
}

TEST_P(FreeStepVersusModel, WithoutMotorsTheStepIsSemiImplicitEulerOnTheBiasForces) {
  PlantOptions o = rigid_body_only();
  o.joint_limits = false;
  o.contact.enabled = false;  // random states may put links into each other
  const double worst = worst_first_step_error(load_shipped(GetParam()), o, false, 20261223);
  std::printf("%s, no motors: worst relative error %.2e\n", GetParam().c_str(), worst);
}

TEST_P(FreeStepVersusModel, WithRigidGearsTheRotorsAddTheirArmature) {
  PlantOptions o;
  o.flexible = false;
  o.friction = false;
  o.saturation = false;
  o.joint_limits = false;
  o.contact.enabled = false;  // random states may put links into each other
  const double worst = worst_first_step_error(load_shipped(GetParam()), o, true, 20261224);
  std::printf("%s, rigid gears: worst relative error %.2e\n", GetParam().c_str(), worst);
}

INSTANTIATE_TEST_SUITE_P(Arms, FreeStepVersusModel,
                         ::testing::Values("planar_2link", "puma560", "panda"),
                         model::testing::RobotName());

// Out-of-range payloads throw and leave the plant as it was.
TEST(Payload, ABadPayloadIsRefusedAndChangesNothing) {
  Plant plant(load_shipped("planar_2link"), rigid_body_only());
  plant.set_payload(0.5, Eigen::Vector3d(0.1, 0.0, 0.0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(plant.set_payload(-0.1, Eigen::Vector3d::Zero()), PlantError);
  EXPECT_THROW(plant.set_payload(nan, Eigen::Vector3d::Zero()), PlantError);
  EXPECT_THROW(plant.set_payload(plant.max_payload_mass() * 1.01, Eigen::Vector3d::Zero()),
               PlantError);
  EXPECT_THROW(plant.set_payload(1.0, Eigen::Vector3d(0.0, 0.0, kMaxPayloadOffset + 0.01)),
               PlantError);
  EXPECT_THROW(plant.set_payload(1.0, Eigen::Vector3d(nan, 0.0, 0.0)), PlantError);
  EXPECT_EQ(plant.payload().mass, 0.5);
  EXPECT_EQ(plant.payload().com, Eigen::Vector3d(0.1, 0.0, 0.0));
}

}  // namespace
}  // namespace arm::plant
