// The linear-in-parameters form of Koditschek (1987), sec. 5.3: tau = Y(q, q', q'') p.
#include "arm/model/parameters.hpp"

#include <gtest/gtest.h>

#include <random>

#include "arm/model/dynamics.hpp"
#include "test_support.hpp"

namespace arm::model {
namespace {

using testing::load_shipped;
using testing::random_configuration;
using testing::random_parameters;
using testing::random_vector;
using testing::relative_error;

using EveryRobot = testing::EveryShippedRobot;

TEST_P(EveryRobot, RegressorTimesTrueParametersEqualsInverseDynamics) {
  Data data(model_);
  const Eigen::VectorXd p = parameters(model_);
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd q = random_configuration(model_, rng_);
    const Eigen::VectorXd qd = random_vector(model_.dof(), 2.0, rng_);
    const Eigen::VectorXd qdd = random_vector(model_.dof(), 5.0, rng_);
    const Eigen::VectorXd y_p = regressor(model_, data, q, qd, qdd) * p;
    // Same recursion, summed in a different order: equal to round-off.
    EXPECT_LT(relative_error(y_p, inverse_dynamics(model_, data, q, qd, qdd)), 1e-11);
  }
}

TEST_P(EveryRobot, RegressorTimesRandomValidParametersEqualsTheirInverseDynamics) {
  Data data(model_);
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd p = random_parameters(model_, rng_);
    const Model estimate = with_parameters(model_, p);
    const Eigen::VectorXd q = random_configuration(model_, rng_);
    const Eigen::VectorXd qd = random_vector(model_.dof(), 2.0, rng_);
    const Eigen::VectorXd qdd = random_vector(model_.dof(), 5.0, rng_);
    // Y does not depend on p: the regressor of the true model times p-hat is the estimate's
    // inverse dynamics.
    const Eigen::VectorXd y_p = regressor(model_, data, q, qd, qdd) * p;
    Data estimate_data(estimate);
    EXPECT_LT(relative_error(y_p, inverse_dynamics(estimate, estimate_data, q, qd, qdd)), 1e-11);
  }
}

TEST_P(EveryRobot, ParametersRoundTripThroughWithParameters) {
  const Eigen::VectorXd p = random_parameters(model_, rng_);
  EXPECT_LT(relative_error(parameters(with_parameters(model_, p)), p), 1e-14);
  EXPECT_LT(
      relative_error(parameters(with_parameters(model_, parameters(model_))), parameters(model_)),
      1e-14);
}

TEST_P(EveryRobot, WithParametersRefusesWrongSizeAndNegativeMassNamingTheBody) {
  EXPECT_THROW(with_parameters(model_, Eigen::VectorXd::Zero(3)), ModelError);
  Eigen::VectorXd p = parameters(model_);
  const int last = model_.dof() - 1;
  p[kParametersPerBody * last] = -1.0;
  try {
    (void)with_parameters(model_, p);
    FAIL() << "negative mass accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find(model_.bodies[last].name), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, EveryRobot, ::testing::ValuesIn(testing::shipped_robots()),
                         testing::RobotName());

TEST(PhysicalConsistency, AcceptsABoxAndRefusesTriangleInequalityBreach) {
  Inertial box;
  box.mass = 2.0;
  box.com = Eigen::Vector3d(0.1, 0.0, 0.0);
  box.inertia_com = Eigen::Vector3d(0.1, 0.2, 0.25).asDiagonal();  // 0.1 + 0.2 >= 0.25
  EXPECT_TRUE(is_physically_consistent(body_parameters(box)));
  Inertial rod = box;
  rod.inertia_com = Eigen::Vector3d(0.1, 0.1, 0.3).asDiagonal();  // 0.1 + 0.1 < 0.3
  std::string why;
  EXPECT_FALSE(is_physically_consistent(body_parameters(rod), &why));
  EXPECT_NE(why.find("triangle"), std::string::npos) << why;
  Inertial massless = box;
  massless.mass = 0.0;
  EXPECT_FALSE(is_physically_consistent(body_parameters(massless), &why));
}

TEST(PhysicalConsistency, BodyParametersAreAboutTheOriginByParallelAxes) {
  Inertial in;
  in.mass = 3.0;
  in.com = Eigen::Vector3d(0.0, 0.5, 0.0);
  in.inertia_com = Eigen::Matrix3d::Identity() * 0.01;
  const auto p = body_parameters(in);
  EXPECT_DOUBLE_EQ(p[0], 3.0);
  EXPECT_DOUBLE_EQ(p[2], 1.5);                // m c_y
  EXPECT_DOUBLE_EQ(p[4], 0.01 + 3.0 * 0.25);  // Ixx about the origin
  EXPECT_DOUBLE_EQ(p[7], 0.01);               // Iyy: the COM lies on y
  EXPECT_DOUBLE_EQ(p[9], 0.01 + 3.0 * 0.25);  // Izz
}

}  // namespace
}  // namespace arm::model
