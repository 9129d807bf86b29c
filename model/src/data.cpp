#include "arm/model/data.hpp"

namespace arm::model {

// Eigen 3.4's LLT(Index) leaves the factor's status word uninitialised, and copying or moving
// such an LLT reads it (UBSan: an invalid ComputationInfo): mass_llt is sized in place and
// factors the identity once, so a Data is a valid value from the start.
Data::Data(const Model& model) : mass_llt(model.dof()) {
  const auto n = static_cast<std::size_t>(model.dof());
  const int dof = model.dof();
  parent_R_body.assign(n, Eigen::Matrix3d::Identity());
  parent_p_body.assign(n, Eigen::Vector3d::Zero());
  world_T_body.assign(n, Eigen::Isometry3d::Identity());
  omega.assign(n, Eigen::Vector3d::Zero());
  velocity.assign(n, Eigen::Vector3d::Zero());
  alpha.assign(n, Eigen::Vector3d::Zero());
  accel.assign(n, Eigen::Vector3d::Zero());
  force.assign(n, Eigen::Vector3d::Zero());
  moment.assign(n, Eigen::Vector3d::Zero());
  composite.assign(n, Matrix6d::Zero());
  tau = Eigen::VectorXd::Zero(dof);
  coriolis = Eigen::VectorXd::Zero(dof);
  gravity = Eigen::VectorXd::Zero(dof);
  bias = Eigen::VectorXd::Zero(dof);
  zero = Eigen::VectorXd::Zero(dof);
  qdd = Eigen::VectorXd::Zero(dof);
  mass = Eigen::MatrixXd::Zero(dof, dof);
  jacobian = Eigen::MatrixXd::Zero(6, dof);
  regressor = Eigen::MatrixXd::Zero(dof, Eigen::Index{10} * dof);
  mass_llt.compute(Eigen::MatrixXd::Identity(dof, dof));
}

}  // namespace arm::model
