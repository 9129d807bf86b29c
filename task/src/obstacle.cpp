// Signed distance to the primitive obstacles (sphere, box, cylinder) and their bounding spheres.
// Distances are exact Euclidean distances to the surface outside; inside, the (negative) depth
// to the nearest face, so the gradient is the outward normal of the nearest surface point
// everywhere except on the medial set (where it is one of the one-sided normals).
#include "arm/task/obstacle.hpp"

#include <algorithm>
#include <cmath>

namespace arm::task {
namespace {

double sign_of(double x) { return x < 0.0 ? -1.0 : 1.0; }

SurfaceDistance sphere_distance(const Eigen::Vector3d& local, double radius) {
  const double n = local.norm();
  SurfaceDistance out;
  out.distance = n - radius;
  // At the centre every direction is a normal; pick +z.
  out.gradient = n > 0.0 ? Eigen::Vector3d(local / n) : Eigen::Vector3d::UnitZ();
  return out;
}

SurfaceDistance box_distance(const Eigen::Vector3d& local, const Eigen::Vector3d& half) {
  const Eigen::Vector3d excess = local.cwiseAbs() - half;  // per axis, > 0 outside that slab
  SurfaceDistance out;
  const Eigen::Vector3d outside = excess.cwiseMax(0.0);
  const double outside_norm = outside.norm();
  if (outside_norm > 0.0) {
    out.distance = outside_norm;
    for (int i = 0; i < 3; ++i) out.gradient[i] = sign_of(local[i]) * outside[i] / outside_norm;
    return out;
  }
  int axis = 0;
  for (int i = 1; i < 3; ++i) {
    if (excess[i] > excess[axis]) axis = i;
  }
  out.distance = excess[axis];
  out.gradient.setZero();
  out.gradient[axis] = sign_of(local[axis]);
  return out;
}

SurfaceDistance cylinder_distance(const Eigen::Vector3d& local, double radius, double half_len) {
  const double rho = std::hypot(local.x(), local.y());
  const Eigen::Vector3d radial =
      rho > 0.0 ? Eigen::Vector3d(local.x() / rho, local.y() / rho, 0.0) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d axial(0.0, 0.0, sign_of(local.z()));
  const double er = rho - radius;
  const double ez = std::abs(local.z()) - half_len;
  SurfaceDistance out;
  if (er > 0.0 && ez > 0.0) {  // nearest point on a rim circle
    out.distance = std::hypot(er, ez);
    out.gradient = (er * radial + ez * axial) / out.distance;
  } else if (er > ez) {  // side wall: outside it only, or inside and nearest to it
    out.distance = er;
    out.gradient = radial;
  } else {  // a cap
    out.distance = ez;
    out.gradient = axial;
  }
  return out;
}

}  // namespace

SurfaceDistance surface_distance(const Obstacle& obstacle, const Eigen::Vector3d& point) {
  const Eigen::Matrix3d r = obstacle.pose.linear();
  const Eigen::Vector3d local = r.transpose() * (point - obstacle.pose.translation());
  SurfaceDistance out;
  switch (obstacle.shape) {
    case Obstacle::Shape::kSphere:
      out = sphere_distance(local, obstacle.dims[0]);
      break;
    case Obstacle::Shape::kBox:
      out = box_distance(local, 0.5 * obstacle.dims);
      break;
    case Obstacle::Shape::kCylinder:
      out = cylinder_distance(local, obstacle.dims[0], 0.5 * obstacle.dims[1]);
      break;
  }
  out.gradient = r * out.gradient;
  return out;
}

double bounding_radius(const Obstacle& obstacle) {
  switch (obstacle.shape) {
    case Obstacle::Shape::kSphere:
      return obstacle.dims[0];
    case Obstacle::Shape::kBox:
      return 0.5 * obstacle.dims.norm();
    case Obstacle::Shape::kCylinder:
      return std::hypot(obstacle.dims[0], 0.5 * obstacle.dims[1]);
  }
  return 0.0;
}

}  // namespace arm::task
