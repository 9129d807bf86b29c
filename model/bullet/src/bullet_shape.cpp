#include "arm/model/bullet_shape.hpp"

#include <BulletCollision/btBulletCollisionCommon.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace arm::model {

std::unique_ptr<btCollisionShape> make_bullet_shape(const Shape& shape, double inflate) {
  if (!std::isfinite(inflate) || inflate < 0.0) {
    throw std::invalid_argument(
        fmt::format("make_bullet_shape: inflation must be finite and >= 0, got {}", inflate));
  }
  const double bullet_margin = std::max(inflate, kMinBulletMargin);
  const Eigen::Vector3d& size = shape.size;
  switch (shape.kind) {
    case Shape::Kind::kSphere:
      return std::make_unique<btSphereShape>(size.x() + inflate);
    case Shape::Kind::kBox: {
      auto box = std::make_unique<btBoxShape>(
          btVector3(size.x() / 2 + inflate, size.y() / 2 + inflate, size.z() / 2 + inflate));
      box->setMargin(bullet_margin);
      return box;
    }
    case Shape::Kind::kCylinder: {
      auto cylinder = std::make_unique<btCylinderShapeZ>(
          btVector3(size.x() + inflate, size.x() + inflate, size.y() / 2 + inflate));
      cylinder->setMargin(bullet_margin);
      return cylinder;
    }
    case Shape::Kind::kMesh: {
      if (shape.vertices.empty()) {
        throw std::invalid_argument(
            fmt::format("make_bullet_shape: mesh '{}' has no vertices", shape.mesh_file));
      }
      auto hull = std::make_unique<btConvexHullShape>();
      for (const auto& v : shape.vertices) {
        hull->addPoint(btVector3(v.x(), v.y(), v.z()), false);
      }
      // The margin is added outside the points (the support point moves out by it).
      hull->setMargin(bullet_margin);
      hull->recalcLocalAabb();
      return hull;
    }
  }
  throw std::logic_error("make_bullet_shape: unknown shape kind");
}

double bullet_inflation(const Shape& shape, double inflate) {
  return shape.kind == Shape::Kind::kMesh ? std::max(inflate, kMinBulletMargin) : inflate;
}

btTransform to_bullet(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d& r = pose.linear();
  const Eigen::Vector3d& p = pose.translation();
  return btTransform(
      btMatrix3x3(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
      btVector3(p.x(), p.y(), p.z()));
}

}  // namespace arm::model
