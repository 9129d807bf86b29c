// Sec. 2.2.2's quadratic Lyapunov function for PD on the 1-DOF arm: the constants of eq. 8 against
// an independent eigenvalue computation, and Theorem 2's envelope against the plant under bounded
// disturbances from random starts.
#include "arm/controller/pendulum_pd_bound.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <iostream>
#include <random>

#include "../model/test_support.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"
#include "closed_loop.hpp"

namespace arm::controller {
namespace {

// Tolerance 1e-12 relative: closed-form 2x2 eigenvalues against Eigen's symmetric solver, both in
// double precision on entries of order 1e-4..1e2.
TEST(PendulumPdBound, Eq8ConstantsEqualAnIndependentEigenvalueComputation) {
  for (const double M : {2.29e-4, 1.0, 7.5}) {
    for (const double w : {0.5, 3.0}) {
      const double z = 0.7 * std::sqrt(M);
      const double g = 1.5 * std::max(z / std::sqrt(M), 0.5 * (1 + z * z / M));
      const PendulumPdBound b = pendulum_pd_bound(M, w, z, g, 0.1);
      ASSERT_TRUE(b.valid) << b.reason;
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> ep(b.P), eq(b.Q);
      EXPECT_NEAR(b.nu_P, ep.eigenvalues()[0], 1e-12 * ep.eigenvalues()[1]);
      EXPECT_NEAR(b.mu_P, ep.eigenvalues()[1], 1e-12 * ep.eigenvalues()[1]);
      EXPECT_NEAR(b.nu_Q, eq.eigenvalues()[0], 1e-12 * eq.eigenvalues()[1]);
      // Q is what the derivative gives: (P A1 + A1^T P) / 2 = -(zeta w / M) Q.
      Eigen::Matrix2d A1;
      A1 << 0, 1, -w * w / M, -2 * z * w / M;
      const Eigen::Matrix2d lhs = 0.5 * (b.P * A1 + A1.transpose() * b.P);
      EXPECT_LT((lhs + (z * w / M) * b.Q).norm(), 1e-12 * lhs.norm());
      EXPECT_DOUBLE_EQ(b.bounds.alpha1, 0.5 * b.nu_P);
      EXPECT_DOUBLE_EQ(b.bounds.alpha4, 0.1 * b.mu_P);
    }
  }
}

TEST(PendulumPdBound, RefusesAGammaBelowEq6OrEq7) {
  const double M = 1.0, w = 1.0, z = 2.0;  // eq. 6: g > 2; eq. 7: 2 g - 1 > 4, g > 2.5
  EXPECT_NE(pendulum_pd_bound(M, w, z, 1.9, 0.1).reason.find("eq. 6"), std::string::npos);
  EXPECT_NE(pendulum_pd_bound(M, w, z, 2.2, 0.1).reason.find("eq. 7"), std::string::npos);
  EXPECT_TRUE(pendulum_pd_bound(M, w, z, 2.6, 0.1).valid);
  EXPECT_FALSE(pendulum_pd_bound(M, w, -1.0, 2.6, 0.1).valid);
}

// The plant (rigid 1-DOF arm, no gravity torque) under pd_setpoint (kp = w^2, kd = 2 zeta w:
// natural frequency 2 rad/s, damping ratio 0.7) plus a disturbance torque that jumps to a new
// random value in [-M delta_0, M delta_0] every 50 ms, so |d| <= delta_0 = 0.05 rad/s^2 in
// e' = A1 e + d. From 100 random starts (|e1| <= 1 rad, |e2| <= 1 rad/s) the error stays inside
// Theorem 2's envelope at every step for 6 s. No tolerance beyond the plant's own accuracy: the
// plant integrates this linear system with a relative error of order (w_n dt)^2 = 4e-6, while
// the envelope's smallest slack over all runs is printed. How loose it is: its limit (0.64 rad)
// is 68 times the largest late error seen and 51 times the exact limit under the worst constant
// disturbance (delta_0 / w_n^2 = 0.0125 rad): Cauchy-Schwarz on e^T P d and the eigenvalue
// spread of P. The check below keeps it within 100x, so a regression that loosens it shows.
TEST(PendulumPdBound, Theorem2EnvelopeHoldsFrom100RandomStartsWithBoundedDisturbances) {
  const model::RobotDescription robot = model::testing::load_shipped("pendulum_1dof");
  model::Data d(robot.model);
  const double M = model::mass_matrix(robot.model, d, Eigen::VectorXd::Zero(1))(0, 0);
  const double w = std::sqrt(4.0 * M), z = 0.7 * std::sqrt(M), delta0 = 0.05;
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double worst = 0.0, late_error = 0.0, ultimate = 0.0;
  for (int run = 0; run < 100; ++run) {
    const Eigen::Vector2d e0(unit(rng), unit(rng));
    const PendulumPdBound b = best_pendulum_pd_bound(M, w, z, delta0, e0.norm());
    ASSERT_TRUE(b.valid) << b.reason;
    const Envelope env = theorem2_envelope(b.bounds, e0.norm());
    ultimate = env.ultimate;
    auto law = default_registry().create("pd_setpoint");
    ControlContext c;
    c.model = robot.model;
    ASSERT_TRUE(law->configure(c, {{"kp", {w * w}}, {"kd", {2.0 * z * w}}}).ok);
    plant::Plant plant(robot, testing::rigid_plant_options());
    plant.set_state(Eigen::VectorXd::Constant(1, e0[0]), Eigen::VectorXd::Constant(1, e0[1]));
    const Reference ref{
        Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), {}, {}};
    double tau_d = 0.0;
    for (int k = 0; k <= 6000; ++k) {
      const plant::Measurement& y = plant.measurement();
      const double t = 1e-3 * k;
      const JointState s{t, y.q, y.qd};
      if (k == 0) law->activate(s, ref);
      const double e = std::hypot(y.q[0], y.qd[0]);
      worst = std::max(worst, e / env.at(t));
      if (t > 5.0) late_error = std::max(late_error, e);
      ASSERT_LE(e, env.at(t)) << "run " << run << " at t = " << t;
      if (k % 50 == 0) tau_d = M * delta0 * unit(rng);
      plant.step(
          {plant::InputMode::kTorque, law->compute(s, ref) + Eigen::VectorXd::Constant(1, tau_d)});
    }
  }
  std::cout << "PD 1-DOF under |d| <= " << delta0 << ": worst |e| / envelope " << worst
            << ", largest late |e| " << late_error << ", envelope limit " << ultimate << "\n";
  EXPECT_LE(worst, 1.0);
  EXPECT_LT(ultimate / late_error, 100.0) << "the envelope says nothing";
}

}  // namespace
}  // namespace arm::controller
