// The joint-space dynamics the plant steps with, from Bullet's InverseDynamics tree (built from the
// plant's btMultiBody): its CRBA mass matrix against the model library's CRBA and against the
// response the plant used before, Bullet's articulated-body response to one unit torque per joint
// (M^-1 column by column, calcAccelerationDeltasMultiDof); its Newton-Euler bias forces
// B(q, q') q' + k(q) against the model library's RNEA, and the free acceleration
// M^-1 (tau - bias) they give against the velocity step the plant took before, Bullet's
// articulated-body algorithm (computeAccelerationsArticulatedBodyAlgorithmMultiDof). On the
// 2-link, PUMA 560 and Panda at random postures (and velocities and torques).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "../model/test_support.hpp"
#include "arm/model/data.hpp"
#include "arm/model/dynamics.hpp"
#include "bullet_arm.hpp"

namespace arm::plant {
namespace {

using model::testing::load_shipped;
using model::testing::random_configuration;
using model::testing::random_vector;
using model::testing::relative_error;

constexpr int kPostures = 50;

// Both CRBAs are exact algorithms on the same inertial parameters, evaluated in double in
// different frames (Bullet's links sit at each body's COM along its principal axes, from an
// eigen-decomposition of the model's inertia; the model library works in the URDF frames), so
// they differ by rounding only: the worst of the 150 postures is 1.3e-15 (relative, Frobenius).
// 1e-13 leaves a factor of ~100 for other compilers and libms and is ten orders below any
// modelling error (a wrong frame, axis or inertia changes M at 1e-3 or more). Bullet's floors for
// massless or inertia-free bodies (bullet_arm.cpp: 1e-9 kg, 1e-12 kg m^2) stay below it too.
constexpr double kMassMatrixTolerance = 1e-13;

// The unit-torque responses are M^-1 from an articulated-body pass, M from the CRBA, so M A - I
// carries the rounding of both amplified by M's condition number (the Panda's wrist links are far
// lighter than its shoulder): the worst seen is 1.4e-14. 1e-11 bounds it with the same margin;
// a response that missed a link or a coupling term would be off at 1e-3 or more.
constexpr double kInverseTolerance = 1e-11;

struct Bullet {
  explicit Bullet(const model::Model& m) : arm(m, m.gravity) {}
  detail::BulletArm arm;
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
};

void set_posture(detail::BulletArm& arm, const Eigen::VectorXd& q) {
  for (int i = 0; i < arm.dof(); ++i) arm.set_joint(i, q[i], 0.0);
}

// M^-1 as the plant computed it before: Bullet's response to a unit torque at each joint, after
// an articulated-body pass at q (h = 0: the pass factors, the velocities stay).
Eigen::MatrixXd unit_torque_responses(Bullet& b) {
  const int n = b.arm.dof();
  b.arm.articulated_body_step(Eigen::VectorXd::Zero(n), 0.0);
  Eigen::VectorXd force = Eigen::VectorXd::Zero(6 + n), response(6 + n);
  Eigen::MatrixXd a(n, n);
  for (int j = 0; j < n; ++j) {
    force[6 + j] = 1.0;
    b.arm.multibody().calcAccelerationDeltasMultiDof(force.data(), response.data(), b.scratch_r,
                                                     b.scratch_v);
    force[6 + j] = 0.0;
    a.col(j) = response.tail(n);
  }
  return a;
}

class BulletTreeDynamicsVersus : public ::testing::TestWithParam<std::string> {};

TEST_P(BulletTreeDynamicsVersus, TheModelLibrarysCrbaAtRandomPostures) {
  const model::Model m = load_shipped(GetParam()).model;
  model::Data data(m);
  Bullet b(m);
  std::mt19937 rng(20261214);
  Eigen::MatrixXd mass(m.dof(), m.dof());
  for (int k = 0; k < kPostures; ++k) {
    const Eigen::VectorXd q = random_configuration(m, rng);
    set_posture(b.arm, q);
    b.arm.mass_matrix(mass);
    const Eigen::MatrixXd& reference = model::mass_matrix(m, data, q);
    EXPECT_LT(relative_error(mass, reference), kMassMatrixTolerance) << "posture " << k;
    EXPECT_EQ(mass, mass.transpose()) << "posture " << k;  // both triangles written alike
  }
}

TEST_P(BulletTreeDynamicsVersus, TheUnitTorqueResponsesAtRandomPostures) {
  const model::Model m = load_shipped(GetParam()).model;
  Bullet b(m);
  std::mt19937 rng(20261215);
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(m.dof(), m.dof());
  Eigen::MatrixXd mass(m.dof(), m.dof());
  for (int k = 0; k < kPostures; ++k) {
    set_posture(b.arm, random_configuration(m, rng));
    b.arm.mass_matrix(mass);
    const Eigen::MatrixXd a = unit_torque_responses(b);
    EXPECT_LT(relative_error(mass * a, identity), kInverseTolerance) << "posture " << k;
    const Eigen::MatrixXd from_factor = mass.llt().solve(identity);
    EXPECT_LT(relative_error(from_factor, a), kInverseTolerance) << "posture " << k;
  }
}

// The states of the bias-force tests: joint speeds up to 3 rad/s (the three arms' joint-speed
// limits are 1.5 to 5.7 rad/s; there the velocity products are of the order of gravity's torques)
// and joint torques up to 10 N m.
constexpr int kStates = 200;
constexpr double kSpeed = 3.0;    // [rad/s]
constexpr double kTorque = 10.0;  // [N m]

// The tree's Newton-Euler pass and the model library's RNEA are exact recursions on the same
// inertial parameters in different frames (see kMassMatrixTolerance), so they differ by rounding:
// the worst of the 600 states is 3.6e-15 (Panda; relative, 2-norm), 6.1e-15 for the velocity
// products alone (gravity off). 1e-12 leaves a factor of ~160; a wrong gravity setting (the tree's
// default is (0, 0, -9.8) m/s^2, the robot files' 9.81: 1.3e-3 to 2.1e-3 when the plant's is not
// set), sign or frame is off by 1e-3 or more.
constexpr double kBiasTolerance = 1e-12;

// M^-1 (tau - bias) from the CRBA and the Newton-Euler pass against the articulated-body pass:
// different algorithms (the ABA never forms M), so the rounding of both is amplified by M's
// condition number, as for kInverseTolerance: the worst seen is 2.2e-14 (Panda); bounded by the
// same 1e-11. A missed velocity product (Bullet's ABA includes the gyroscopic term, setUseGyroTerm)
// or gravity term would be off by 1e-3 or more.
constexpr double kAccelerationTolerance = 1e-11;

TEST_P(BulletTreeDynamicsVersus, TheBiasForcesEqualTheModelLibrarysRnea) {
  const model::Model m = load_shipped(GetParam()).model;
  model::Data data(m);
  Bullet b(m);
  detail::BulletArm weightless(m, Eigen::Vector3d::Zero());
  std::mt19937 rng(20261223);
  const int n = m.dof();
  Eigen::MatrixXd mass(n, n);
  Eigen::VectorXd bias(n);
  double worst = 0.0, worst_weightless = 0.0;
  for (int k = 0; k < kStates; ++k) {
    const Eigen::VectorXd q = random_configuration(m, rng);
    const Eigen::VectorXd qd = random_vector(n, kSpeed, rng);
    for (int i = 0; i < n; ++i) {
      b.arm.set_joint(i, q[i], qd[i]);
      weightless.set_joint(i, q[i], qd[i]);
    }
    b.arm.dynamics(mass, bias);
    const Eigen::VectorXd reference =
        model::inverse_dynamics(m, data, q, qd, Eigen::VectorXd::Zero(n));
    const double error = relative_error(bias, reference);
    worst = std::max(worst, error);
    EXPECT_LT(error, kBiasTolerance) << "state " << k;
    EXPECT_LT(relative_error(mass, model::mass_matrix(m, data, q)), kMassMatrixTolerance)
        << "state " << k << ": the mass matrix after the Newton-Euler pass";
    // Gravity off: the velocity products alone, B(q, q') q'.
    weightless.dynamics(mass, bias);
    const double weightless_error = relative_error(bias, model::coriolis(m, data, q, qd));
    worst_weightless = std::max(worst_weightless, weightless_error);
    EXPECT_LT(weightless_error, kBiasTolerance) << "state " << k;
  }
  std::printf("%s: bias forces vs RNEA, worst relative error %.2e (gravity off: %.2e)\n",
              GetParam().c_str(), worst, worst_weightless);
}

TEST_P(BulletTreeDynamicsVersus, TheFreeAccelerationEqualsTheArticulatedBodyStep) {
  const model::Model m = load_shipped(GetParam()).model;
  Bullet b(m);
  std::mt19937 rng(20261224);
  const int n = m.dof();
  Eigen::MatrixXd mass(n, n);
  Eigen::VectorXd bias(n), stepped(n);
  double worst = 0.0;
  for (int k = 0; k < kStates; ++k) {
    const Eigen::VectorXd q = random_configuration(m, rng);
    const Eigen::VectorXd qd = random_vector(n, kSpeed, rng);
    const Eigen::VectorXd tau = random_vector(n, kTorque, rng);
    for (int i = 0; i < n; ++i) b.arm.set_joint(i, q[i], qd[i]);
    b.arm.dynamics(mass, bias);
    const Eigen::VectorXd from_tree = mass.llt().solve(tau - bias);
    // Bullet's velocity step over h = 1 s from the same state: q' + q''.
    b.arm.articulated_body_step(tau, 1.0);
    for (int i = 0; i < n; ++i) stepped[i] = b.arm.qd(i) - qd[i];
    const double error = relative_error(from_tree, stepped);
    worst = std::max(worst, error);
    EXPECT_LT(error, kAccelerationTolerance) << "state " << k;
  }
  std::printf("%s: M^-1 (tau - bias) vs the articulated-body step, worst relative error %.2e\n",
              GetParam().c_str(), worst);
}

INSTANTIATE_TEST_SUITE_P(Arms, BulletTreeDynamicsVersus,
                         ::testing::Values("planar_2link", "puma560", "panda"),
                         model::testing::RobotName());

TEST(BulletTreeDynamics, FollowsTheJointPositionsOfTheMultibody) {
  const model::Model m = load_shipped("panda").model;
  model::Data data(m);
  Bullet b(m);
  std::mt19937 rng(7);
  Eigen::MatrixXd mass(m.dof(), m.dof());
  const Eigen::VectorXd q1 = random_configuration(m, rng), q2 = random_configuration(m, rng);
  set_posture(b.arm, q1);
  b.arm.mass_matrix(mass);
  set_posture(b.arm, q2);
  b.arm.mass_matrix(mass);  // the tree's kinematics are recomputed, not cached from q1
  EXPECT_LT(relative_error(mass, model::mass_matrix(m, data, q2)), kMassMatrixTolerance);
}

// The RK4 stages' evaluations at a given (q, q') (dynamics_at, bias_at: the mass matrix's lower
// triangle only, Bullet's matrix zeroed once at construction instead of every call) against the
// step's own at the multibody's state, interleaved with full mass matrices at other postures.
// Exact equality: both run the same Bullet passes on the same doubles (set_joint stores q, q'
// as given), so any difference is a stale or missed entry, not rounding.
TEST(BulletTreeDynamics, StageEvaluationsEqualTheStepsOwnAtTheSameState) {
  const model::Model m = load_shipped("panda").model;
  Bullet b(m);
  std::mt19937 rng(11);
  const int n = m.dof();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixXd full(n, n), stage(n, n);
  Eigen::VectorXd bias(n), stage_bias(n), bias_only(n);
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = random_configuration(m, rng);
    const Eigen::VectorXd qd = random_vector(n, kSpeed, rng);
    set_posture(b.arm, random_configuration(m, rng));
    b.arm.mass_matrix(full);  // a full matrix at another posture in between
    stage.setConstant(nan);
    b.arm.dynamics_at(q, qd, stage, stage_bias);
    b.arm.bias_at(q, qd, bias_only);
    for (int i = 0; i < n; ++i) b.arm.set_joint(i, q[i], qd[i]);
    b.arm.dynamics(full, bias);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        if (i >= j) {
          EXPECT_EQ(stage(i, j), full(i, j)) << "state " << k << ", M(" << i << ", " << j << ")";
        } else {
          EXPECT_TRUE(std::isnan(stage(i, j))) << "state " << k << ": above the diagonal written";
        }
      }
    }
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(stage_bias[i], bias[i]) << "state " << k << ", joint " << i;
      EXPECT_EQ(bias_only[i], bias[i]) << "state " << k << ", joint " << i;
    }
  }
}

}  // namespace
}  // namespace arm::plant
