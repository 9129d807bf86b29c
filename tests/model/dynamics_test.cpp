// Properties of M(q), B(q,q')q', k(q) and energy that hold for every rigid arm, checked on every
// shipped robot at random states.
#include "arm/model/dynamics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "test_support.hpp"

namespace arm::model {
namespace {

using testing::load_shipped;
using testing::random_configuration;
using testing::random_vector;
using testing::relative_error;

using EveryRobot = testing::EveryShippedRobot;

TEST_P(EveryRobot, MassMatrixIsSymmetricPositiveDefinite) {
  Data data(model_);
  for (int s = 0; s < 200; ++s) {
    const Eigen::VectorXd q = random_configuration(model_, rng_);
    const Eigen::MatrixXd m = mass_matrix(model_, data, q);
    // CRBA fills both triangles from the same product, so they agree to round-off.
    EXPECT_LT(relative_error(m.transpose(), m), 1e-14) << "q = " << q.transpose();
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues()[0];
    EXPECT_GT(smallest, 0.0) << "q = " << q.transpose();
  }
}

// Koditschek (1987), Corollary 3: q'^T (M'(q) - 2 B(q, q')) q' = 0, i.e.
// q'^T M' q' = 2 q'^T (B q'). M' = dM/dt along the motion, by central differences with step h in
// time.
TEST_P(EveryRobot, SkewSymmetryOfCorollary3HoldsAlongTheMotion) {
  Data data(model_);
  const double h = 1e-5;
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd q = random_configuration(model_, rng_);
    const Eigen::VectorXd qd = random_vector(model_.dof(), 2.0, rng_);
    const Eigen::MatrixXd m_plus = mass_matrix(model_, data, q + h * qd);
    const Eigen::MatrixXd m_minus = mass_matrix(model_, data, q - h * qd);
    const Eigen::MatrixXd m_dot = (m_plus - m_minus) / (2.0 * h);
    const double lhs = qd.dot(m_dot * qd);
    const double rhs = 2.0 * qd.dot(coriolis(model_, data, q, qd));
    // Central differences err by O(h^2 |M'''|) ~ 1e-10 and O(eps |M| / h) ~ 1e-11 relative to
    // |M| |q'|^2 |q'|; 1e-7 of that scale leaves three orders of margin and still fails on any
    // wrong sign or missing term (those are O(1) of the scale).
    const double scale = mass_matrix(model_, data, q).norm() * qd.squaredNorm() * qd.norm();
    EXPECT_NEAR(lhs, rhs, 1e-7 * scale) << "q = " << q.transpose() << ", qd = " << qd.transpose();
  }
}

TEST_P(EveryRobot, GravityIsGradientOfPotentialEnergy) {
  Data data(model_);
  const double h = 1e-6;
  double weight = 0.0;  // sum m_i |g| [N], sets the scale of k per metre of reach
  for (const Body& b : model_.bodies) weight += b.inertial.mass * model_.gravity.norm();
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd q = random_configuration(model_, rng_);
    const Eigen::VectorXd k = gravity(model_, data, q);
    for (int j = 0; j < model_.dof(); ++j) {
      Eigen::VectorXd dq = Eigen::VectorXd::Zero(model_.dof());
      dq[j] = h;
      const double fd =
          (potential_energy(model_, data, q + dq) - potential_energy(model_, data, q - dq)) /
          (2.0 * h);
      // U ~ weight x 1 m; central differences err by eps |U| / h ~ 1e-10 weight.
      EXPECT_NEAR(k[j], fd, 1e-7 * std::max(weight, 1.0))
          << "joint " << j << ", q = " << q.transpose();
    }
  }
}

TEST_P(EveryRobot, KineticEnergyFromBodyVelocitiesEqualsHalfQdTransposeMQd) {
  Data data(model_);
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd q = random_configuration(model_, rng_);
    const Eigen::VectorXd qd = random_vector(model_.dof(), 2.0, rng_);
    const double from_m = 0.5 * qd.dot(mass_matrix(model_, data, q) * qd);
    // Two algebraically equal sums of O(n) terms: agreement to 1e-12 relative is round-off.
    EXPECT_NEAR(kinetic_energy(model_, data, q, qd), from_m, 1e-12 * std::max(from_m, 1e-12));
  }
}

TEST_P(EveryRobot, InverseDynamicsEqualsMassMatrixFormOfEquation15) {
  Data data(model_);
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd q = random_configuration(model_, rng_);
    const Eigen::VectorXd qd = random_vector(model_.dof(), 2.0, rng_);
    const Eigen::VectorXd qdd = random_vector(model_.dof(), 5.0, rng_);
    const Eigen::VectorXd tau = inverse_dynamics(model_, data, q, qd, qdd);
    const Eigen::VectorXd sum = mass_matrix(model_, data, q) * qdd + coriolis(model_, data, q, qd) +
                                gravity(model_, data, q);
    // RNEA and CRBA are independent recursions; both are exact up to round-off.
    EXPECT_LT(relative_error(sum, tau), 1e-11);
  }
}

TEST_P(EveryRobot, ForwardDynamicsInvertsInverseDynamics) {
  Data data(model_);
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd q = random_configuration(model_, rng_);
    const Eigen::VectorXd qd = random_vector(model_.dof(), 2.0, rng_);
    const Eigen::VectorXd qdd = random_vector(model_.dof(), 5.0, rng_);
    const Eigen::VectorXd tau = inverse_dynamics(model_, data, q, qd, qdd);
    // Relative error of a Cholesky solve is bounded by cond(M) eps; cond(M) of the shipped arms
    // stays below 1e5, so 1e-9 holds with margin.
    EXPECT_LT(relative_error(forward_dynamics(model_, data, q, qd, tau), qdd), 1e-9);
  }
}

// Free motion (tau = 0, g = 0) conserves kinetic energy; RK4 at dt = 1e-4 s has a global
// error of order dt^4 |d^5 x| T, far below the 1e-9 the test asks for, so a larger drift means
// the dynamics are not conservative (a wrong B q' term does that).
TEST_P(EveryRobot, FreeMotionConservesEnergyUnderRk4) {
  Model model = model_;
  model.gravity.setZero();
  Data data(model);
  const int n = model.dof();
  Eigen::VectorXd q = random_configuration(model, rng_);
  Eigen::VectorXd qd = random_vector(n, 1.0, rng_);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const double e0 = kinetic_energy(model, data, q, qd);
  const double dt = 1e-4;
  for (int k = 0; k < 20000; ++k) {  // 2 s
    testing::rk4_step(model, data, q, qd, zero, dt);
  }
  EXPECT_NEAR(kinetic_energy(model, data, q, qd), e0, 1e-9 * e0);
}

TEST_P(EveryRobot, SampledInertiaBoundsAreTheEigenvaluesAtTheReportedConfigurations) {
  const InertiaBounds b = sample_inertia_bounds(model_, 500, 7);
  ASSERT_EQ(b.samples, 500);
  ASSERT_GT(b.smallest, 0.0);
  ASSERT_GE(b.largest, b.smallest);
  Data data(model_);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig;
  eig.compute(mass_matrix(model_, data, b.q_smallest));
  EXPECT_DOUBLE_EQ(eig.eigenvalues()[0], b.smallest);
  eig.compute(mass_matrix(model_, data, b.q_largest));
  EXPECT_DOUBLE_EQ(eig.eigenvalues()[model_.dof() - 1], b.largest);
  // The same seed draws the same first 500 configurations, so more samples can only widen the
  // bounds: exact comparison, no tolerance needed beyond the identical arithmetic.
  const InertiaBounds wide = sample_inertia_bounds(model_, 5000, 7);
  EXPECT_LE(wide.smallest, b.smallest);
  EXPECT_GE(wide.largest, b.largest);
}

TEST_P(EveryRobot, RefusesJointVectorsOfWrongSizeOrNotFinite) {
  Data data(model_);
  EXPECT_THROW(mass_matrix(model_, data, Eigen::VectorXd::Zero(model_.dof() + 1)), ModelError);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model_.dof());
  q[0] = std::numeric_limits<double>::quiet_NaN();
  try {
    gravity(model_, data, q);
    FAIL() << "NaN accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("q[0]"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, EveryRobot, ::testing::ValuesIn(testing::shipped_robots()),
                         testing::RobotName());

// Koditschek (1987)'s 1-DOF arm (2.1): M is the constant inertia about the joint axis, so nu_M =
// mu_M.
TEST(Pendulum, InertiaBoundsCollapseToTheConstantInertia) {
  const Model m = load_shipped("pendulum_1dof").model;
  const InertiaBounds b = sample_inertia_bounds(m, 100, 3);
  const Body& body = m.bodies[0];
  const Eigen::Vector3d c = body.inertial.com;
  const Eigen::Vector3d z = body.joint.axis;
  // Parallel axes: I_axis = z^T I_c z + m |c - (c.z) z|^2.
  const double about_axis =
      z.dot(body.inertial.inertia_com * z) + body.inertial.mass * (c - c.dot(z) * z).squaredNorm();
  EXPECT_NEAR(b.smallest, about_axis, 1e-12 * about_axis);
  EXPECT_NEAR(b.largest, about_axis, 1e-12 * about_axis);
}

}  // namespace
}  // namespace arm::model
