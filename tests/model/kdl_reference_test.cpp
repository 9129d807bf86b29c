// Cross-check of the model library against Orocos KDL, an independent implementation of the
// same recursive algorithms, on every shipped robot: forward kinematics, the end-effector
// Jacobian, M(q), B(q, q') q', k(q) and inverse dynamics, over reproducible random states.
//
// Tolerance: 1e-9 relative to the (Frobenius) norm of KDL's result, with an absolute floor of
// 1e-12 for references that are (nearly) zero. Both sides are double-precision recursive
// algorithms (RNEA / CRBA / FK products) doing O(n) operations, n <= 7, on O(1) quantities
// (lengths ~1 m, masses ~1-10 kg, |q'|, |q''| <= 2), so their round-off is a few multiples of
// 1e-16 times the size of the result; a disagreement above ~1e-12 relative therefore means the
// two describe different mechanics (a frame, axis, inertia or sign convention), not round-off.
// 1e-9 leaves three orders of margin for cancellation in small results while still catching
// any modelling difference, which shows up at 1e-3 or more.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "arm/model/data.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/kinematics.hpp"
#include "arm/model/loaders.hpp"
#include "arm/model/model.hpp"
#include "kdl_chain.hpp"
#include "test_support.hpp"

namespace {

namespace am = arm::model;
namespace support = arm::model::testing;
using am::kdl::KdlReference;

constexpr int kSamples = 50;
constexpr double kRelativeTolerance = 1e-9;
constexpr double kAbsoluteFloor = 1e-12;
constexpr unsigned kSeed = 5601u;

struct State {
  Eigen::VectorXd q, qd, qdd;
  KDL::JntArray kq, kqd, kqdd;
};

std::string format(const Eigen::MatrixXd& m) {
  const Eigen::IOFormat fmt(17, 0, ", ", ";\n", "", "", "[", "]");
  std::ostringstream os;
  os << m.format(fmt);
  return os.str();
}

class KdlReferenceTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    try {
      robot_.emplace(support::load_shipped(GetParam()));
    } catch (const std::exception& e) {
      FAIL() << "cannot load shipped robot '" << GetParam() << "': " << e.what();
    }
    try {
      kdl_ = std::make_unique<KdlReference>(model());
    } catch (const std::exception& e) {
      FAIL() << "cannot convert '" << GetParam() << "' to a KDL chain: " << e.what();
    }
    ASSERT_EQ(static_cast<int>(kdl_->chain.getNrOfJoints()), model().dof());
    data_ = std::make_unique<am::Data>(model());

    std::mt19937 rng(kSeed);
    for (int i = 0; i < kSamples; ++i) {
      State s;
      s.q = support::random_configuration(model(), rng);
      s.qd = support::random_vector(model().dof(), 2.0, rng);
      s.qdd = support::random_vector(model().dof(), 2.0, rng);
      s.kq = am::kdl::to_kdl_joints(s.q);
      s.kqd = am::kdl::to_kdl_joints(s.qd);
      s.kqdd = am::kdl::to_kdl_joints(s.qdd);
      states_.push_back(std::move(s));
    }
  }

  const am::Model& model() const { return robot_->model; }
  am::Data& data() { return *data_; }
  KdlReference& kdl() { return *kdl_; }

  /// Runs `compute(state, ours, reference)` on every state and expects
  /// relative_error(ours, reference) <= kRelativeTolerance; on failure reports how many states
  /// disagree and the worst one in full (state, both results, the difference).
  template <class Compute>
  void expect_matches_kdl(const char* quantity, Compute compute) {
    double worst = 0.0;
    int worst_index = -1, failures = 0;
    Eigen::MatrixXd worst_ours, worst_ref;
    for (int i = 0; i < kSamples; ++i) {
      Eigen::MatrixXd ours, ref;
      compute(states_[i], ours, ref);
      if (HasFatalFailure()) return;
      ASSERT_EQ(ours.rows(), ref.rows()) << quantity;
      ASSERT_EQ(ours.cols(), ref.cols()) << quantity;
      const double err = support::relative_error(ours, ref, kAbsoluteFloor);
      if (!(err <= kRelativeTolerance)) ++failures;
      // A NaN counts as the worst error and is kept once seen.
      if (worst_index < 0 || (!std::isnan(worst) && (std::isnan(err) || err > worst))) {
        worst = err;
        worst_index = i;
        worst_ours = ours;
        worst_ref = ref;
      }
    }
    std::printf("[   INFO   ] %s %s: max relative error vs KDL %.3g over %d states\n",
                GetParam().c_str(), quantity, worst, kSamples);
    const State& s = states_[worst_index];
    EXPECT_LE(worst, kRelativeTolerance)
        << GetParam() << " " << quantity << ": " << failures << " of " << kSamples
        << " states disagree with KDL; worst relative error " << worst << " at state "
        << worst_index << "\n q   = " << format(s.q.transpose())
        << "\n qd  = " << format(s.qd.transpose()) << "\n qdd = " << format(s.qdd.transpose())
        << "\n ours =\n"
        << format(worst_ours) << "\n KDL =\n"
        << format(worst_ref) << "\n ours - KDL =\n"
        << format(worst_ours - worst_ref);
  }

  std::optional<am::RobotDescription> robot_;
  std::unique_ptr<KdlReference> kdl_;
  std::unique_ptr<am::Data> data_;
  std::vector<State> states_;
};

TEST_P(KdlReferenceTest, EndEffectorRotationMatchesKdlFkSolverPos) {
  expect_matches_kdl("end-effector rotation",
                     [&](const State& s, Eigen::MatrixXd& ours, Eigen::MatrixXd& ref) {
                       KDL::Frame f;
                       ASSERT_EQ(kdl().fk.JntToCart(s.kq, f), 0);
                       ours = am::end_effector_pose(model(), data(), s.q).linear();
                       ref = am::kdl::to_eigen(f.M);
                     });
}

TEST_P(KdlReferenceTest, EndEffectorPositionMatchesKdlFkSolverPos) {
  expect_matches_kdl("end-effector position",
                     [&](const State& s, Eigen::MatrixXd& ours, Eigen::MatrixXd& ref) {
                       KDL::Frame f;
                       ASSERT_EQ(kdl().fk.JntToCart(s.kq, f), 0);
                       ours = am::end_effector_pose(model(), data(), s.q).translation();
                       ref = am::kdl::to_eigen(f.p);
                     });
}

// KDL's Jacobian: rows 0-2 linear velocity, 3-5 angular velocity (KDL::Twist order), reference
// point at the chain tip (the end-effector origin), base-frame axes (chainjnttojacsolver.hpp);
// the same convention as end_effector_jacobian (kinematics.hpp).
TEST_P(KdlReferenceTest, EndEffectorJacobianMatchesKdlChainJntToJacSolver) {
  expect_matches_kdl("end-effector Jacobian",
                     [&](const State& s, Eigen::MatrixXd& ours, Eigen::MatrixXd& ref) {
                       KDL::Jacobian j(kdl().chain.getNrOfJoints());
                       ASSERT_EQ(kdl().jac.JntToJac(s.kq, j), 0);
                       ours = am::end_effector_jacobian(model(), data(), s.q);
                       ref = j.data;
                     });
}

TEST_P(KdlReferenceTest, MassMatrixMatchesKdlChainDynParam) {
  expect_matches_kdl("mass matrix",
                     [&](const State& s, Eigen::MatrixXd& ours, Eigen::MatrixXd& ref) {
                       KDL::JntSpaceInertiaMatrix h(kdl().chain.getNrOfJoints());
                       ASSERT_EQ(kdl().dyn.JntToMass(s.kq, h), 0);
                       ours = am::mass_matrix(model(), data(), s.q);
                       ref = h.data;
                     });
}

TEST_P(KdlReferenceTest, CoriolisMatchesKdlChainDynParam) {
  expect_matches_kdl("Coriolis B(q,qd) qd",
                     [&](const State& s, Eigen::MatrixXd& ours, Eigen::MatrixXd& ref) {
                       KDL::JntArray c(kdl().chain.getNrOfJoints());
                       ASSERT_EQ(kdl().dyn.JntToCoriolis(s.kq, s.kqd, c), 0);
                       ours = am::coriolis(model(), data(), s.q, s.qd);
                       ref = c.data;
                     });
}

TEST_P(KdlReferenceTest, GravityMatchesKdlChainDynParam) {
  expect_matches_kdl("gravity k(q)",
                     [&](const State& s, Eigen::MatrixXd& ours, Eigen::MatrixXd& ref) {
                       KDL::JntArray g(kdl().chain.getNrOfJoints());
                       ASSERT_EQ(kdl().dyn.JntToGravity(s.kq, g), 0);
                       ours = am::gravity(model(), data(), s.q);
                       ref = g.data;
                     });
}

TEST_P(KdlReferenceTest, InverseDynamicsMatchesKdlRecursiveNewtonEuler) {
  expect_matches_kdl("inverse dynamics",
                     [&](const State& s, Eigen::MatrixXd& ours, Eigen::MatrixXd& ref) {
                       KDL::JntArray tau(kdl().chain.getNrOfJoints());
                       ASSERT_EQ(kdl().rne.CartToJnt(s.kq, s.kqd, s.kqdd, kdl().wrenches, tau), 0);
                       ours = am::inverse_dynamics(model(), data(), s.q, s.qd, s.qdd);
                       ref = tau.data;
                     });
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, KdlReferenceTest,
                         ::testing::ValuesIn(support::shipped_robots()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           return param_info.param;
                         });

// The conversion in kdl_chain.hpp passes Inertial::inertia_com (about the COM) as the third
// argument of KDL::RigidBodyInertia. Guard that reading of rigidbodyinertia.hpp: KDL must
// store the inertia about the reference point, I_o = I_c + m (|c|^2 1 - c c^T).
TEST(KdlConventions, RigidBodyInertiaTakesRotationalInertiaAboutCom) {
  am::Inertial in;
  in.mass = 2.5;
  in.com = Eigen::Vector3d(0.1, -0.2, 0.3);
  in.inertia_com << 0.04, 0.001, -0.002, 0.001, 0.05, 0.003, -0.002, 0.003, 0.06;
  const KDL::RigidBodyInertia kdl_inertia = am::kdl::to_kdl_inertia(in);
  const KDL::RotationalInertia about_origin = kdl_inertia.getRotationalInertia();
  const Eigen::Matrix3d expected =
      in.inertia_com +
      in.mass * (in.com.squaredNorm() * Eigen::Matrix3d::Identity() - in.com * in.com.transpose());
  Eigen::Matrix3d stored;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) stored(r, c) = about_origin.data[3 * r + c];
  EXPECT_LE(support::relative_error(stored, expected), 1e-14) << format(stored);
  EXPECT_DOUBLE_EQ(kdl_inertia.getMass(), in.mass);
  EXPECT_LE(support::relative_error(am::kdl::to_eigen(kdl_inertia.getCOG()), in.com), 1e-14);
}

}  // namespace
