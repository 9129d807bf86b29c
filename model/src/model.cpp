#include "arm/model/model.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace arm::model {

int Model::frame_index(const std::string& frame_name) const {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].name == frame_name) return static_cast<int>(i);
  }
  throw ModelError(fmt::format("robot '{}' has no frame (link) named '{}'", name, frame_name));
}

int Model::joint_index(const std::string& joint_name) const {
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i].joint.name == joint_name) return static_cast<int>(i);
  }
  throw ModelError(fmt::format("robot '{}' has no moving joint named '{}'", name, joint_name));
}

double bounding_radius(const Shape& shape) {
  switch (shape.kind) {
    case Shape::Kind::kSphere:
      return shape.size.x();
    case Shape::Kind::kBox:
      return 0.5 * shape.size.norm();
    case Shape::Kind::kCylinder:
      return std::hypot(shape.size.x(), shape.size.y() / 2);
    case Shape::Kind::kMesh: {
      double r = 0.0;
      for (const auto& v : shape.vertices) r = std::max(r, v.norm());
      return r;
    }
  }
  return 0.0;
}

namespace {

bool finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

void validate_inertial(const Model& model, const Body& b) {
  const Inertial& in = b.inertial;
  if (!std::isfinite(in.mass) || in.mass < 0.0) {
    throw ModelError(fmt::format("robot '{}', body '{}': mass {} is not a finite number >= 0",
                                 model.name, b.name, in.mass));
  }
  if (!finite(in.com) || !finite(in.inertia_com)) {
    throw ModelError(
        fmt::format("robot '{}', body '{}': COM or inertia is not finite", model.name, b.name));
  }
  const Eigen::Matrix3d& i = in.inertia_com;
  const double scale = std::max(i.norm(), 1e-300);
  if ((i - i.transpose()).norm() > 1e-12 * scale) {
    throw ModelError(
        fmt::format("robot '{}', body '{}': inertia tensor is not symmetric", model.name, b.name));
  }
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(i).eigenvalues();
  const double tol = 1e-9 * scale;
  if (ev.minCoeff() < -tol) {
    throw ModelError(fmt::format(
        "robot '{}', body '{}': inertia about the COM has principal moments ({}, {}, {}); a "
        "negative moment is not physical",
        model.name, b.name, ev[0], ev[1], ev[2]));
  }
  // Every rigid body has I1 + I2 >= I3 (ascending principal moments); Bullet's multibody, which
  // the plant runs, refuses a body without it, so every tool refuses it here alike. Tolerance:
  // 1e-9 of the tensor's norm, round-off of the eigen-decomposition and of lumping fixed links.
  if (ev[0] + ev[1] < ev[2] - tol) {
    throw ModelError(fmt::format(
        "robot '{}', body '{}': inertia about the COM has principal moments ({}, {}, {}), which "
        "break the triangle inequality {} + {} >= {}: no rigid body has them",
        model.name, b.name, ev[0], ev[1], ev[2], ev[0], ev[1], ev[2]));
  }
}

}  // namespace

void validate(const Model& model) {
  if (model.bodies.empty()) {
    throw ModelError(fmt::format("robot '{}' has no moving joints", model.name));
  }
  if (!model.gravity.allFinite()) {
    throw ModelError(fmt::format("robot '{}': gravity is not finite", model.name));
  }
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    const Body& b = model.bodies[i];
    if (b.parent < -1 || b.parent >= static_cast<int>(i)) {
      throw ModelError(fmt::format("robot '{}', body '{}': parent index {} is not an earlier body",
                                   model.name, b.name, b.parent));
    }
    const Joint& j = b.joint;
    if (std::abs(j.axis.norm() - 1.0) > 1e-9) {
      throw ModelError(
          fmt::format("robot '{}', joint '{}': axis is not a unit vector", model.name, j.name));
    }
    if (!finite(j.origin.matrix())) {
      throw ModelError(
          fmt::format("robot '{}', joint '{}': origin is not finite", model.name, j.name));
    }
    if (std::isnan(j.lower) || std::isnan(j.upper) || j.lower > j.upper) {
      throw ModelError(fmt::format("robot '{}', joint '{}': limits [{}, {}] are not an interval",
                                   model.name, j.name, j.lower, j.upper));
    }
    for (const auto& [what, limit] :
         {std::pair{"effort", j.effort_limit}, std::pair{"velocity", j.velocity_limit}}) {
      if (!(limit > 0.0)) {
        throw ModelError(fmt::format("robot '{}', joint '{}': {} limit {} must be > 0", model.name,
                                     j.name, what, limit));
      }
    }
    validate_inertial(model, b);
  }
  if (model.end_effector < 0 || model.end_effector >= static_cast<int>(model.frames.size())) {
    throw ModelError(fmt::format("robot '{}': end-effector frame index {} is out of range",
                                 model.name, model.end_effector));
  }
  for (const Frame& f : model.frames) {
    if (f.body < -1 || f.body >= model.dof()) {
      throw ModelError(fmt::format("robot '{}', frame '{}': body index {} is out of range",
                                   model.name, f.name, f.body));
    }
  }
}

}  // namespace arm::model
