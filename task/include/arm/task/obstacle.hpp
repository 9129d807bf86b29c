// Obstacles of the task and of the planner: rigid primitive shapes at fixed poses in the base
// frame (obstacle_t's convention), and the signed distance the potentials are built on.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace arm::task {

/// A rigid primitive obstacle, pose in the base frame (same convention as obstacle_t).
struct Obstacle {
  enum class Shape { kSphere = 1, kBox = 2, kCylinder = 3 };
  int id = 0;
  std::string name;
  Shape shape = Shape::kSphere;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< obstacle frame in the base frame
  /// Sphere: radius, 0, 0. Box: full side lengths x, y, z. Cylinder: radius, full length
  /// along obstacle z, 0. [m]
  Eigen::Vector3d dims = Eigen::Vector3d::Zero();
};

/// Signed distance from a point (base frame) to an obstacle's surface [m] (negative inside) and
/// its gradient with respect to the point (the unit outward normal where it is defined).
struct SurfaceDistance {
  double distance = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
};
SurfaceDistance surface_distance(const Obstacle& obstacle, const Eigen::Vector3d& point);
/// Radius of the smallest sphere about the obstacle's centroid that holds it [m]
/// (the navigation function's sphere world uses it).
double bounding_radius(const Obstacle& obstacle);

}  // namespace arm::task
