// The plant's rigid-body integrators (plant.integrator): RK4's order of convergence (the
// plant's fourth-order Runge-Kutta-Nystrom against classical RK4 of the model library) and energy
// on the Panda's passive swing, and each layer of the plant (motors with rigid and flexible
// transmissions, friction, hard stops) still doing its job under RK4.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "../model/test_support.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/plant/plant.hpp"

namespace arm::plant {
namespace {

using model::testing::load_shipped;

// The Panda without joint limits (a swing must measure the integrator, not a stop).
model::RobotDescription free_panda() {
  model::RobotDescription r = load_shipped("panda");
  for (model::Body& b : r.model.bodies) {
    b.joint.lower = -std::numeric_limits<double>::infinity();
    b.joint.upper = std::numeric_limits<double>::infinity();
  }
  return r;
}

PlantOptions rigid(Integrator integrator, double dt) {
  PlantOptions o;
  o.integrator = integrator;
  o.dt = dt;
  o.motors = false;
  o.friction = false;
  o.saturation = false;
  o.contact.enabled = false;  // the links' own motion: the free swings fold the Panda onto itself
  return o;
}

Eigen::VectorXd swing_start() {
  Eigen::VectorXd q(7);
  q << 0.3, -0.5, 0.4, -1.8, 0.2, 1.2, 0.5;
  return q;
}

// The passive swing from rest at swing_start(), `seconds` long; q at the end.
Eigen::VectorXd swing(const model::RobotDescription& r, const PlantOptions& o, double seconds) {
  Plant plant(r, o);
  plant.set_state(swing_start(), Eigen::VectorXd::Zero(7));
  const Input zero{InputMode::kTorque, Eigen::VectorXd::Zero(7)};
  const long steps = std::lround(seconds / o.dt);
  for (long k = 0; k < steps; ++k) plant.step(zero);
  return plant.truth().q;
}

// RK4 on the model library's M q'' = -B q' - k (an independent implementation of the same
// dynamics), the cross-check of the reference.
Eigen::VectorXd model_rk4_swing(const model::Model& m, double seconds, double h) {
  model::Data d(m);
  Eigen::VectorXd q = swing_start(), qd = Eigen::VectorXd::Zero(7);
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
  const long steps = std::lround(seconds / h);
  for (long k = 0; k < steps; ++k) {
    model::testing::rk4_step(m, d, q, qd, tau, h);
  }
  return q;
}

// The error at 0.3 s of the passive swing at dt = 4, 2, 1 ms against the plant's own RK4 at
// 1/16 ms (itself checked against the model library's RK4 at that step: the two share no code
// but the robot file, and agree to 1e-10 rad, far below the 1 ms error). Halving dt must divide
// the error by 2^4 = 16 for a fourth-order method; the tolerance [12, 20] allows the
// higher-order terms at 4 ms (a semi-implicit Euler step gives 2, a second-order one 4, so a
// wrong stage weight fails).
TEST(Rk4, ConvergesAtFourthOrderOnThePassiveSwing) {
  const auto r = free_panda();
  constexpr double kT = 0.3;
  const Eigen::VectorXd reference = swing(r, rigid(Integrator::kRk4, 0.3 / 4800), kT);
  const Eigen::VectorXd cross = model_rk4_swing(r.model, kT, 0.3 / 4800);
  ASSERT_LT((reference - cross).cwiseAbs().maxCoeff(), 1e-10) << "the two references part";
  double previous = 0.0;
  for (const double dt : {4e-3, 2e-3, 1e-3}) {
    const double error =
        (swing(r, rigid(Integrator::kRk4, dt), kT) - reference).cwiseAbs().maxCoeff();
    std::printf("RK4 passive swing at %g ms: error %.3e rad at 0.3 s\n", dt * 1e3, error);
    if (previous > 0.0) {
      EXPECT_GT(previous / error, 12.0) << "dt " << dt;
      EXPECT_LT(previous / error, 20.0) << "dt " << dt;
    }
    previous = error;
  }
  // The plant's 1 ms step meets the accuracy it is offered for (plant/README.md).
  EXPECT_LT(previous, 1e-5);
  const double euler =
      (swing(r, rigid(Integrator::kSemiImplicitEuler, 1e-3), kT) - reference).cwiseAbs().maxCoeff();
  EXPECT_GT(euler, 100.0 * previous) << "the semi-implicit step is the less accurate one";
}

// The energy of the hanging swing (0.5 rad from the stable hanging equilibrium, gravity only,
// plant_bench's "hanging") over 10 s at 1 ms: RK4 within 1e-6 of the largest kinetic energy
// (the bound plant/README.md states; measured 2.3e-9), the semi-implicit step beyond it (its
// energy error oscillates at ~w h of the motion's energy, 2.1e-2 here).
double hanging_drift(const PlantOptions& o, const model::RobotDescription& r) {
  Plant plant(r, o);
  Eigen::VectorXd q0(7);
  q0 << 0.0, 2.4, 0.0, -1.0, 1.0, 1.6, 0.1;
  plant.set_state(q0, Eigen::VectorXd::Zero(7));
  const double e0 = plant.mechanical_energy();
  model::Data d(r.model);
  const Input zero{InputMode::kTorque, Eigen::VectorXd::Zero(7)};
  double worst = 0.0, peak_kinetic = 0.0;
  for (int k = 0; k < 10000; ++k) {
    plant.step(zero);
    worst = std::max(worst, std::abs(plant.mechanical_energy() - e0));
    peak_kinetic = std::max(peak_kinetic,
                            model::kinetic_energy(r.model, d, plant.truth().q, plant.truth().qd));
  }
  return worst / peak_kinetic;
}

TEST(Rk4, KeepsTheEnergyOfTheHangingSwingWithinOnePartInAMillion) {
  const auto r = free_panda();
  const double rk4 = hanging_drift(rigid(Integrator::kRk4, 1e-3), r);
  const double euler = hanging_drift(rigid(Integrator::kSemiImplicitEuler, 1e-3), r);
  std::printf("hanging swing, max |E - E0| / max T over 10 s: RK4 %.3e, semi-implicit %.3e\n", rk4,
              euler);
  EXPECT_LT(rk4, 1e-6);
  EXPECT_GT(euler, 1e-6);
}

// Motors with rigid gears: the rotors are the armature N^2 J_m inside the RK4 stages, so the
// passive swing (torque command 0: the current amplifier drives no current, no back-EMF acts)
// keeps the energy of links and rotors as well as the rigid arm does.
TEST(Rk4, WithRigidGearsTheRotorsSwingInsideTheStagesAndKeepTheEnergy) {
  const auto r = free_panda();
  PlantOptions o = rigid(Integrator::kRk4, 1e-3);
  o.motors = true;
  o.flexible = false;
  const double rk4 = hanging_drift(o, r);
  o.integrator = Integrator::kSemiImplicitEuler;
  const double euler = hanging_drift(o, r);
  std::printf("hanging swing with rigid gears: RK4 %.3e, semi-implicit %.3e\n", rk4, euler);
  EXPECT_LT(rk4, 1e-6);
  EXPECT_GT(euler, 1e-6);
}

// Flexible transmissions keep their trapezoidal (implicit) treatment, their torque held over the
// step at its implicit value while the links' own forces are integrated by RK4 (a splitting, of
// first order in the coupling). The swing of the default plant without friction, 0.3 s, against
// the same plant at 1/16 ms: RK4 at 1 ms within 1e-4 rad (measured 3.7e-6: the coupling's error
// is small beside the links'), and at most 1/100 of the semi-implicit step's error (2.1e-3).
TEST(Rk4, WithFlexibleTransmissionsTheSwingConvergesToTheSameMotion) {
  const auto r = free_panda();
  PlantOptions o;
  o.friction = false;
  o.integrator = Integrator::kRk4;
  PlantOptions fine = o;
  fine.dt = 1e-3 / 16;
  const Eigen::VectorXd reference = swing(r, fine, 0.3);
  const double rk4 = (swing(r, o, 0.3) - reference).cwiseAbs().maxCoeff();
  o.integrator = Integrator::kSemiImplicitEuler;
  fine.integrator = Integrator::kSemiImplicitEuler;
  const double euler = (swing(r, o, 0.3) - swing(r, fine, 0.3)).cwiseAbs().maxCoeff();
  std::printf("flexible panda swing at 1 ms vs 1/16 ms: RK4 %.3e rad, semi-implicit %.3e rad\n",
              rk4, euler);
  EXPECT_LT(rk4, 1e-4);
  EXPECT_LT(rk4, 1e-2 * euler);
}

// Friction: on the 7-DOF arm (no motors, no gravity) a wrist torque below breakaway moves
// nothing at all (a stuck joint takes the semi-implicit position step, q + h q'+ with q'+ = 0),
// above it the wrist slides and the other joints stay stuck. 1e-12 rad allows only round-off.
TEST(Rk4, FrictionHoldsAStuckJointExactlyAndLetsItSlipAboveBreakaway) {
  const auto r = load_shipped("panda");
  PlantOptions o;
  o.integrator = Integrator::kRk4;
  o.motors = false;
  o.saturation = false;
  o.joint_limits = false;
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
  EXPECT_LT(plant.truth().qd.cwiseAbs().maxCoeff(), 1e-12);
  tau[6] = 1.5 * f.stiction;
  for (int k = 0; k < 30; ++k) plant.step(Input{InputMode::kTorque, tau});
  EXPECT_GT(plant.truth().qd[6], 2.0 * f.stribeck_velocity);
  EXPECT_LT((plant.truth().q - q0).head(6).cwiseAbs().maxCoeff(), 1e-12);
}

// Hard stops, on the default plant (motors, flexible transmissions, friction) under RK4: Panda
// joint 4 driven into its upper limit stops on it, never past it (1e-9 rad: round-off), rests on
// it still (|q'| < 1e-6 rad/s: a held joint takes the semi-implicit position step, so it ends
// exactly on the limit) and leaves it when the torque reverses.
TEST(Rk4, AHardStopHoldsTheJointOnItsLimitAndReleasesIt) {
  const auto r = load_shipped("panda");
  PlantOptions o;
  o.integrator = Integrator::kRk4;
  Plant plant(r, o);
  model::Data d(r.model);
  Eigen::VectorXd q0(7);
  q0 << 0.0, -0.785, 0.0, -0.5, 0.0, 1.571, 0.785;
  plant.set_state(q0, Eigen::VectorXd::Zero(7));
  const double upper = r.model.bodies[3].joint.upper;
  const auto command = [&](double push) {
    const Eigen::VectorXd& q = plant.truth().q;
    Eigen::VectorXd tau = 100.0 * (q0 - q) - 10.0 * plant.truth().qd;
    tau += model::gravity(r.model, d, q);
    tau[3] = push + model::gravity(r.model, d, q)[3];
    return Input{InputMode::kTorque, tau};
  };
  bool reached = false;
  for (int k = 0; k < 1000; ++k) {
    plant.step(command(10.0));
    ASSERT_LE(plant.truth().q[3], upper + 1e-9) << "step " << k << ": the stop was passed";
    reached = reached || plant.truth().q[3] >= upper - 1e-9;
  }
  ASSERT_TRUE(reached);
  EXPECT_NEAR(plant.truth().q[3], upper, 1e-9);
  EXPECT_LT(std::abs(plant.truth().qd[3]), 1e-6);
  EXPECT_TRUE(plant.truth().joint_flags[3] & joint_flag::kAtUpperLimit);
  for (int k = 0; k < 300; ++k) plant.step(command(-10.0));
  EXPECT_LT(plant.truth().q[3], upper - 0.05) << "the torque reversed: the joint leaves the stop";
}

// The same commands give the same states, bit for bit, under RK4 too (lockstep runs).
TEST(Rk4, TheSameCommandSequenceGivesBitIdenticalStates) {
  const auto r = load_shipped("panda");
  PlantOptions o;
  o.integrator = Integrator::kRk4;
  const auto run = [&] {
    Plant plant(r, o);
    for (int k = 0; k < 200; ++k) {
      plant.step(Input{InputMode::kTorque, Eigen::VectorXd::Constant(7, 5.0 * std::sin(0.05 * k))});
    }
    return plant.truth().q;
  };
  const Eigen::VectorXd a = run(), b = run();
  for (int i = 0; i < 7; ++i) EXPECT_EQ(a[i], b[i]);
}

}  // namespace
}  // namespace arm::plant
