// Shared helpers for the model tests: the shipped robots and reproducible random states.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

#include "arm/model/data.hpp"
#include "arm/model/loaders.hpp"

namespace arm::model::testing {

/// A robot shipped under launch/robots/.
RobotDescription load_shipped(const std::string& name);

/// The names of every shipped robot.
std::vector<std::string> shipped_robots();

/// q uniform inside the joint limits; infinite limits are clamped to [-pi, pi].
Eigen::VectorXd random_configuration(const Model& model, std::mt19937& rng);

/// n entries uniform in [-bound, bound].
Eigen::VectorXd random_vector(int n, double bound, std::mt19937& rng);

/// |a - ref| / max(|ref|, floor) in the Frobenius norm.
double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref, double floor = 1e-12);

/// A test run once per shipped robot, with its model and a reproducible random generator.
class EveryShippedRobot : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { model_ = load_shipped(GetParam()).model; }
  Model model_;
  std::mt19937 rng_{20261213};
};

/// Names parameterized tests after the robot.
struct RobotName {
  std::string operator()(const ::testing::TestParamInfo<std::string>& info) const {
    return info.param;
  }
};

/// A random physically consistent set of ten parameters for every body of the model.
Eigen::VectorXd random_parameters(const Model& model, std::mt19937& rng);

/// One classical RK4 step of h on the model library's M q'' = tau - B q' - k (tau held): the
/// independent reference the plant's integrators are compared with.
void rk4_step(const Model& m, Data& d, Eigen::VectorXd& q, Eigen::VectorXd& qd,
              const Eigen::VectorXd& tau, double h);

}  // namespace arm::model::testing
