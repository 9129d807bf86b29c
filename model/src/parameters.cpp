#include "arm/model/parameters.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "arm/model/dynamics.hpp"
#include "spatial.hpp"

namespace arm::model {

namespace {

using Block = Eigen::Matrix<double, 6, kParametersPerBody>;

// L(v) with I v = L(v) [Ixx, Ixy, Ixz, Iyy, Iyz, Izz]^T for a symmetric I.
Eigen::Matrix<double, 3, 6> inertia_product(const Eigen::Vector3d& v) {
  Eigen::Matrix<double, 3, 6> l;
  l << v.x(), v.y(), v.z(), 0, 0, 0,  //
      0, v.x(), 0, v.y(), v.z(), 0,   //
      0, 0, v.x(), 0, v.y(), v.z();
  return l;
}

}  // namespace

// Each body's Newton-Euler wrench [n; f] at its origin is linear in its own ten parameters:
//   f = a m + (alpha^ + w^ w^) (m c),   n = -a^ (m c) + (L(alpha) + w^ L(w)) I.
// The wrench is carried to every ancestor and projected on that joint's axis.
const Eigen::MatrixXd& regressor(const Model& model, Data& data, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) {
  check_joint_vector(model, q, "q");
  check_joint_vector(model, qd, "qd");
  check_joint_vector(model, qdd, "qdd");
  detail::update_joint_transforms(model, data, q);
  detail::forward_pass(model, data, qd, qdd, /*with_gravity=*/true);
  data.regressor.setZero();
  for (int i = 0; i < model.dof(); ++i) {
    const Eigen::Vector3d& w = data.omega[i];
    const Eigen::Vector3d& al = data.alpha[i];
    const Eigen::Vector3d& a = data.accel[i];
    const Eigen::Matrix3d ws = detail::skew(w);
    Block block = Block::Zero();
    block.block<3, 3>(0, 1) = -detail::skew(a);
    block.block<3, 6>(0, 4) = inertia_product(al) + ws * inertia_product(w);
    block.block<3, 1>(3, 0) = a;
    block.block<3, 3>(3, 1) = detail::skew(al) + ws * ws;
    for (int j = i;;) {
      data.regressor.block<1, kParametersPerBody>(j, Eigen::Index{kParametersPerBody} * i) =
          detail::motion_subspace(model.bodies[j].joint).transpose() * block;
      if (model.bodies[j].parent < 0) break;
      block = detail::force_to_parent(data.parent_R_body[j], data.parent_p_body[j], block);
      j = model.bodies[j].parent;
    }
  }
  return data.regressor;
}

Eigen::Matrix<double, kParametersPerBody, 1> body_parameters(const Inertial& inertial) {
  const Eigen::Matrix3d io = detail::inertia_about_origin(inertial);
  Eigen::Matrix<double, kParametersPerBody, 1> p;
  p << inertial.mass, inertial.mass * inertial.com, io(0, 0), io(0, 1), io(0, 2), io(1, 1),
      io(1, 2), io(2, 2);
  return p;
}

Inertial body_inertial(const Eigen::Matrix<double, kParametersPerBody, 1>& p) {
  Inertial in;
  in.mass = p[0];
  in.com = in.mass > 0.0 ? Eigen::Vector3d(p.segment<3>(1) / in.mass) : Eigen::Vector3d::Zero();
  Eigen::Matrix3d io;
  io << p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9];
  const Eigen::Vector3d& c = in.com;
  in.inertia_com =
      io - in.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  return in;
}

bool is_physically_consistent(const Eigen::Matrix<double, kParametersPerBody, 1>& p,
                              std::string* reason) {
  auto fail = [&](const std::string& why) {
    if (reason != nullptr) *reason = why;
    return false;
  };
  if (!p.allFinite()) return fail("a parameter is not finite");
  if (p[0] <= 0.0) return fail(fmt::format("mass {} is not positive", p[0]));
  const Inertial in = body_inertial(p);
  const Eigen::Vector3d ev =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(in.inertia_com).eigenvalues();
  if (ev[0] <= 0.0) {
    return fail(
        fmt::format("inertia about the COM is not positive definite (smallest "
                    "principal moment {})",
                    ev[0]));
  }
  if (ev[0] + ev[1] < ev[2] * (1.0 - 1e-12)) {
    return fail(fmt::format("principal moments ({}, {}, {}) break the triangle inequality", ev[0],
                            ev[1], ev[2]));
  }
  return true;
}

Eigen::VectorXd parameters(const Model& model) {
  Eigen::VectorXd p(Eigen::Index{kParametersPerBody} * model.dof());
  for (int i = 0; i < model.dof(); ++i) {
    p.segment<kParametersPerBody>(Eigen::Index{kParametersPerBody} * i) =
        body_parameters(model.bodies[i].inertial);
  }
  return p;
}

// The check a parameter estimate must pass before dynamics are computed with it: weaker than
// is_physically_consistent so that idealised bodies (zero mass with an axis inertia, as the
// PUMA's first link in the published tables) stay usable.
static bool is_usable(const Eigen::Matrix<double, kParametersPerBody, 1>& p, std::string* why) {
  if (!p.allFinite()) {
    *why = "a parameter is not finite";
    return false;
  }
  if (p[0] < 0.0) {
    *why = fmt::format("mass {} is negative", p[0]);
    return false;
  }
  if (p[0] == 0.0 && p.segment<3>(1).norm() != 0.0) {
    *why = "mass is zero but the first moment m c is not";
    return false;
  }
  const Inertial in = body_inertial(p);
  const double ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(in.inertia_com).eigenvalues()[0];
  if (ev < -1e-12 * std::max(1.0, in.inertia_com.norm())) {
    *why = fmt::format("inertia about the COM has a negative principal moment {}", ev);
    return false;
  }
  return true;
}

Model with_parameters(const Model& model, const Eigen::VectorXd& p) {
  if (p.size() != Eigen::Index{kParametersPerBody} * model.dof()) {
    throw ModelError(
        fmt::format("parameter vector has {} entries; robot '{}' needs {} (10 per "
                    "body)",
                    p.size(), model.name, kParametersPerBody * model.dof()));
  }
  Model out = model;
  for (int i = 0; i < model.dof(); ++i) {
    const Eigen::Matrix<double, kParametersPerBody, 1> pi =
        p.segment<kParametersPerBody>(Eigen::Index{kParametersPerBody} * i);
    std::string why;
    if (!is_usable(pi, &why)) {
      throw ModelError(fmt::format("parameters of body '{}' of robot '{}' are not usable: {}",
                                   model.bodies[i].name, model.name, why));
    }
    out.bodies[i].inertial = body_inertial(pi);
  }
  return out;
}

Model with_point_mass(const Model& model, int body, double mass, const Eigen::Vector3d& com) {
  if (body < 0 || body >= model.dof()) {
    throw ModelError(fmt::format("point mass on body {}: robot '{}' has bodies 0 to {}", body,
                                 model.name, model.dof() - 1));
  }
  if (!std::isfinite(mass) || mass < 0.0) {
    throw ModelError(fmt::format("point mass must be a finite number >= 0 kg, got {}", mass));
  }
  if (!com.allFinite()) throw ModelError("point mass position (com) has a non-finite entry");
  Eigen::VectorXd p = parameters(model);
  const Eigen::Matrix3d i =
      mass * (com.squaredNorm() * Eigen::Matrix3d::Identity() - com * com.transpose());
  Eigen::Matrix<double, kParametersPerBody, 1> d;
  d << mass, mass * com.x(), mass * com.y(), mass * com.z(), i(0, 0), i(0, 1), i(0, 2), i(1, 1),
      i(1, 2), i(2, 2);
  p.segment<kParametersPerBody>(Eigen::Index{kParametersPerBody} * body) += d;
  return with_parameters(model, p);
}

}  // namespace arm::model
