// What arm-model prints: every model quantity at one joint state, as text or JSON.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "arm/model/dynamics.hpp"
#include "arm/model/loaders.hpp"

namespace arm::tools {

struct ModelReport {
  std::string robot;
  std::string file;
  Eigen::VectorXd q, qd, qdd;
  std::vector<std::pair<std::string, Eigen::Isometry3d>> frames;
  Eigen::MatrixXd jacobian;
  Eigen::Matrix<double, 6, 1> jacobian_dot_qd;
  Eigen::MatrixXd mass;
  Eigen::VectorXd coriolis, gravity, inverse_dynamics;
  double kinetic = 0.0, potential = 0.0;
  Eigen::MatrixXd regressor;
  std::optional<model::InertiaBounds> bounds;
  bool actuators_assumed = false;  ///< a bare URDF: the default actuator data
  std::vector<model::ActuatorSpec> actuators;
};

/// Computes every quantity of the report. Throws model::ModelError on bad input.
ModelReport compute_report(const model::RobotDescription& robot, const Eigen::VectorXd& q,
                           const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                           int bound_samples);

nlohmann::json to_json(const ModelReport& report);
std::string to_text(const ModelReport& report);

}  // namespace arm::tools
