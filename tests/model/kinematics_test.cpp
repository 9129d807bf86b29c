// The Jacobian and J' q' against finite differences of g(q), on every shipped robot.
#include "arm/model/kinematics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "test_support.hpp"

namespace arm::model {
namespace {

using testing::load_shipped;
using testing::random_configuration;
using testing::random_vector;
using testing::relative_error;

using EveryRobot = testing::EveryShippedRobot;

// Angular velocity w with exp([w] dt) = R(t + h) R(t - h)^T, dt = 2h, to first order.
Eigen::Vector3d rotation_rate(const Eigen::Matrix3d& plus, const Eigen::Matrix3d& minus, double h) {
  const Eigen::AngleAxisd aa(plus * minus.transpose());
  return aa.axis() * aa.angle() / (2.0 * h);
}

TEST_P(EveryRobot, JacobianMatchesFiniteDifferencesOfForwardKinematics) {
  Data data(model_);
  const double h = 1e-6;
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd q = random_configuration(model_, rng_);
    const Eigen::MatrixXd j = end_effector_jacobian(model_, data, q);
    Eigen::MatrixXd fd(6, model_.dof());
    for (int k = 0; k < model_.dof(); ++k) {
      Eigen::VectorXd dq = Eigen::VectorXd::Zero(model_.dof());
      dq[k] = h;
      const Eigen::Isometry3d plus = end_effector_pose(model_, data, q + dq);
      const Eigen::Isometry3d minus = end_effector_pose(model_, data, q - dq);
      fd.col(k).head<3>() = (plus.translation() - minus.translation()) / (2.0 * h);
      fd.col(k).tail<3>() = rotation_rate(plus.linear(), minus.linear(), h);
    }
    // Central differences: truncation O(h^2) ~ 1e-12, round-off O(eps / h) ~ 1e-10 of the
    // arm's reach; 1e-7 relative leaves margin and catches any wrong column (an O(1) error).
    EXPECT_LT(relative_error(j, fd), 1e-7) << "q = " << q.transpose();
  }
}

TEST_P(EveryRobot, JacobianDotTimesVelocityMatchesFiniteDifferenceAlongTheMotion) {
  Data data(model_);
  const double h = 1e-6;
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd q = random_configuration(model_, rng_);
    const Eigen::VectorXd qd = random_vector(model_.dof(), 2.0, rng_);
    const Eigen::MatrixXd j_plus = end_effector_jacobian(model_, data, q + h * qd);
    const Eigen::MatrixXd j_minus = end_effector_jacobian(model_, data, q - h * qd);
    const Vector6d fd = (j_plus - j_minus) / (2.0 * h) * qd;
    const Vector6d jdot_qd = jacobian_dot_times_velocity(model_, data, q, qd);
    // Same error budget as above, scaled by |q'|^2 |J|.
    const double scale = std::max(fd.norm(), 1e-3 * qd.squaredNorm());
    EXPECT_LT((jdot_qd - fd).norm() / scale, 1e-6) << "q = " << q.transpose();
  }
}

TEST_P(EveryRobot, EveryFrameComposesFromItsBodyFrame) {
  Data data(model_);
  const Eigen::VectorXd q = random_configuration(model_, rng_);
  const auto& bodies = forward_kinematics(model_, data, q);
  for (std::size_t f = 0; f < model_.frames.size(); ++f) {
    const Frame& fr = model_.frames[f];
    const Eigen::Isometry3d expect = fr.body < 0 ? fr.offset : bodies[fr.body] * fr.offset;
    EXPECT_LT((frame_pose(model_, data, q, static_cast<int>(f)).matrix() - expect.matrix()).norm(),
              1e-15);
  }
}

TEST_P(EveryRobot, PointJacobianMatchesEndEffectorJacobianAndFiniteDifferences) {
  Data data(model_);
  const double h = 1e-6;
  Eigen::MatrixXd jp(3, model_.dof());
  for (int s = 0; s < 20; ++s) {
    const Eigen::VectorXd q = random_configuration(model_, rng_);
    // At the end effector's own point it is the linear block of the end-effector Jacobian
    // (same formula, so agreement to round-off, 1e-14 of the reach).
    const Eigen::MatrixXd j = end_effector_jacobian(model_, data, q);
    const Frame& ee = model_.end_effector_frame();
    point_jacobian(model_, data, ee.body, ee.offset.translation(), jp);
    EXPECT_LT((jp - j.topRows<3>()).norm(), 1e-14) << "q = " << q.transpose();
    // At an arbitrary point on every body, against central differences of the point's position:
    // truncation O(h^2) ~ 1e-12 and round-off O(eps / h) ~ 1e-10 (reach ~ 1 m), so 1e-7
    // relative catches any wrong column.
    const Eigen::Vector3d offset = random_vector(3, 0.3, rng_);
    for (int b = -1; b < model_.dof(); ++b) {
      forward_kinematics(model_, data, q);
      point_jacobian(model_, data, b, offset, jp);
      Eigen::MatrixXd fd = Eigen::MatrixXd::Zero(3, model_.dof());
      for (int k = 0; k < model_.dof(); ++k) {
        Eigen::VectorXd dq = Eigen::VectorXd::Zero(model_.dof());
        dq[k] = h;
        if (b < 0) continue;
        const Eigen::Vector3d plus = forward_kinematics(model_, data, q + dq)[b] * offset;
        const Eigen::Vector3d minus = forward_kinematics(model_, data, q - dq)[b] * offset;
        fd.col(k) = (plus - minus) / (2.0 * h);
      }
      if (b < 0) {
        EXPECT_EQ(jp.norm(), 0.0);
      } else {
        EXPECT_LT(relative_error(jp, fd, 1e-3), 1e-7) << "body " << b << " q = " << q.transpose();
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, EveryRobot, ::testing::ValuesIn(testing::shipped_robots()),
                         testing::RobotName());

}  // namespace
}  // namespace arm::model
