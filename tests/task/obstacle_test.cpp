// surface_distance against closed forms for spheres, boxes and cylinders (outside, inside,
// gradient = outward normal), bounding_radius, and the control-point cover of the link shapes.
#include "arm/task/obstacle.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "arm/model/kinematics.hpp"
#include "arm/task/objective.hpp"
#include "test_support.hpp"

namespace arm::task {
namespace {

// Closed forms are a handful of operations on O(1) numbers: round-off ~1e-16, so 1e-12.
constexpr double kExact = 1e-12;

Obstacle rotated(Obstacle::Shape shape, const Eigen::Vector3d& dims) {
  Obstacle o;
  o.shape = shape;
  o.dims = dims;
  o.pose = Eigen::Translation3d(0.3, -0.2, 0.5) *
           Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized());
  return o;
}

// The point at `local` in the obstacle frame, in the base frame.
Eigen::Vector3d at(const Obstacle& o, const Eigen::Vector3d& local) { return o.pose * local; }
Eigen::Vector3d dir(const Obstacle& o, const Eigen::Vector3d& local) {
  return o.pose.linear() * local.normalized();
}

void expect_distance(const Obstacle& o, const Eigen::Vector3d& local, double distance,
                     const Eigen::Vector3d& normal_local) {
  const SurfaceDistance d = surface_distance(o, at(o, local));
  EXPECT_NEAR(d.distance, distance, kExact) << "local point " << local.transpose();
  EXPECT_LT((d.gradient - dir(o, normal_local)).norm(), kExact) << "local " << local.transpose();
  // The gradient is also the derivative: central differences, h = 1e-6 m, where the distance is
  // smooth (all points here are away from edges and the medial set by >= 1 cm): truncation
  // O(h^2 / 1 cm) ~ 1e-10, round-off O(eps / h) ~ 1e-10, so 1e-8.
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[k] = h;
    const Eigen::Vector3d p = at(o, local);
    const double fd =
        (surface_distance(o, p + e).distance - surface_distance(o, p - e).distance) / (2.0 * h);
    EXPECT_NEAR(fd, d.gradient[k], 1e-8) << "local " << local.transpose() << " axis " << k;
  }
}

TEST(SurfaceDistance, SphereIsCentreDistanceMinusRadiusOutsideAndInside) {
  const Obstacle o = rotated(Obstacle::Shape::kSphere, {0.2, 0.0, 0.0});
  expect_distance(o, {0.5, 0.0, 0.0}, 0.3, {1.0, 0.0, 0.0});
  expect_distance(o, {0.1, -0.2, 0.2}, 0.3 - 0.2, {0.1, -0.2, 0.2});
  expect_distance(o, {0.0, 0.05, 0.0}, -0.15, {0.0, 1.0, 0.0});
  EXPECT_DOUBLE_EQ(bounding_radius(o), 0.2);
}

TEST(SurfaceDistance, BoxIsDistanceToFaceEdgeOrCornerOutsideAndDepthToNearestFaceInside) {
  const Obstacle o = rotated(Obstacle::Shape::kBox, {0.4, 0.2, 0.6});          // half 0.2, 0.1, 0.3
  expect_distance(o, {0.5, 0.05, -0.1}, 0.3, {1.0, 0.0, 0.0});                 // face +x
  expect_distance(o, {0.0, -0.3, 0.1}, 0.2, {0.0, -1.0, 0.0});                 // face -y
  expect_distance(o, {0.3, 0.3, 0.0}, std::hypot(0.1, 0.2), {0.1, 0.2, 0.0});  // edge
  expect_distance(o, {-0.3, -0.2, 0.4}, std::sqrt(0.01 + 0.01 + 0.01), {-1.0, -1.0, 1.0});
  expect_distance(o, {0.15, 0.0, 0.0}, -0.05, {1.0, 0.0, 0.0});    // inside, nearest +x face
  expect_distance(o, {0.0, 0.0, -0.27}, -0.03, {0.0, 0.0, -1.0});  // inside, nearest -z face
  EXPECT_NEAR(bounding_radius(o), 0.5 * std::sqrt(0.16 + 0.04 + 0.36), kExact);
}

TEST(SurfaceDistance, CylinderIsDistanceToSideCapOrRimOutsideAndDepthInside) {
  const Obstacle o = rotated(Obstacle::Shape::kCylinder, {0.1, 0.6, 0.0});       // r 0.1, half 0.3
  expect_distance(o, {0.3, 0.4, 0.1}, 0.5 - 0.1, {0.3, 0.4, 0.0});               // side
  expect_distance(o, {0.02, -0.03, 0.5}, 0.2, {0.0, 0.0, 1.0});                  // cap +z
  expect_distance(o, {0.0, 0.4, -0.5}, std::hypot(0.3, 0.2), {0.0, 0.3, -0.2});  // rim
  expect_distance(o, {0.06, -0.08 * 0.0, 0.1}, -0.04, {1.0, 0.0, 0.0});          // inside, side
  expect_distance(o, {0.01, 0.0, 0.28}, -0.02, {0.0, 0.0, 1.0});                 // inside, cap
  EXPECT_NEAR(bounding_radius(o), std::hypot(0.1, 0.3), kExact);
}

// Every point of every link's collision shape lies in some control sphere of that body.
class ControlPoints : public model::testing::EveryShippedRobot {};

TEST_P(ControlPoints, CoverEveryCollisionShapeOfEveryBody) {
  const std::vector<ArmPoint> points = control_points(model_, 0.05);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int b = 0; b < model_.dof(); ++b) {
    const model::Body& body = model_.bodies[static_cast<std::size_t>(b)];
    int on_body = 0;
    for (const ArmPoint& p : points) on_body += p.body == b ? 1 : 0;
    EXPECT_GE(on_body, 1) << body.name;
    for (const model::Shape& s : body.collision) {
      for (int k = 0; k < 300; ++k) {
        // A random point of the shape, its surface included (corners and rims are the hardest).
        Eigen::Vector3d local;
        if (s.kind == model::Shape::Kind::kBox) {
          local = 0.5 * s.size.cwiseProduct(Eigen::Vector3d(u(rng_), u(rng_), u(rng_)));
          if (k % 3 == 0) local = 0.5 * s.size.cwiseProduct(local.cwiseSign());  // a corner
        } else if (s.kind == model::Shape::Kind::kCylinder) {
          const double a = M_PI * u(rng_);
          const double r = k % 3 == 0 ? s.size[0] : s.size[0] * std::sqrt(std::abs(u(rng_)));
          const double z = k % 3 == 0 ? 0.5 * s.size[1] : 0.5 * s.size[1] * u(rng_);
          local = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z);
        } else {
          local = s.size[0] * Eigen::Vector3d(u(rng_), u(rng_), u(rng_)).normalized();
        }
        const Eigen::Vector3d in_body = s.origin * local;
        bool covered = false;
        for (const ArmPoint& p : points) {
          // 1e-12 m: the corner points are exactly on the spheres' surfaces.
          if (p.body == b && (in_body - p.offset).norm() <= p.radius + 1e-12) covered = true;
        }
        EXPECT_TRUE(covered) << body.name << " point " << in_body.transpose();
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, ControlPoints,
                         ::testing::ValuesIn(model::testing::shipped_robots()),
                         model::testing::RobotName());

TEST(ControlPoints, SpacingBoundsTheDistanceBetweenNeighbours) {
  const model::Model m = model::testing::load_shipped("planar_2link").model;
  // planar_2link link 1 is a 0.32 m box: ceil(0.32 / 0.05) = 7 spheres 0.32 / 7 m apart.
  int link1 = 0;
  for (const ArmPoint& p : control_points(m, 0.05)) link1 += p.body == 0 ? 1 : 0;
  EXPECT_EQ(link1, 7);
  EXPECT_THROW(control_points(m, 0.0), ObjectiveError);
}

}  // namespace
}  // namespace arm::task
