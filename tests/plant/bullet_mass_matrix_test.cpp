// The mass matrix the plant steps with: Bullet's InverseDynamics CRBA (BulletMassMatrix, built from
// the plant's btMultiBody) against the model library's CRBA, and against the response the plant
// used before, Bullet's articulated-body response to one unit torque per joint (M^-1 column by
// column, calcAccelerationDeltasMultiDof), on the 2-link, PUMA 560 and Panda at random postures.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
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
  b.arm.advance_velocities(Eigen::VectorXd::Zero(n), 0.0);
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

class BulletMassMatrixVersus : public ::testing::TestWithParam<std::string> {};

TEST_P(BulletMassMatrixVersus, TheModelLibrarysCrbaAtRandomPostures) {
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

TEST_P(BulletMassMatrixVersus, TheUnitTorqueResponsesAtRandomPostures) {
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

INSTANTIATE_TEST_SUITE_P(Arms, BulletMassMatrixVersus,
                         ::testing::Values("planar_2link", "puma560", "panda"),
                         model::testing::RobotName());

TEST(BulletMassMatrix, FollowsTheJointPositionsOfTheMultibody) {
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

}  // namespace
}  // namespace arm::plant
