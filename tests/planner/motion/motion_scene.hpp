// The obstacle scene and reproducible random queries the motion-planning tests and the benchmark
// share: five primitive obstacles around the Panda (a sphere, two boxes, a cylinder, a second
// sphere) and start/goal pairs drawn uniformly in the joint limits among the valid configurations.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <utility>
#include <vector>

#include "arm/model/model.hpp"
#include "arm/planner/collision_checker.hpp"
#include "arm/task/obstacle.hpp"

namespace arm::planner::testing {

inline std::vector<task::Obstacle> panda_scene() {
  std::vector<task::Obstacle> scene;
  auto add = [&](int id, const char* name, task::Obstacle::Shape shape, Eigen::Vector3d at,
                 Eigen::Vector3d dims) {
    task::Obstacle o;
    o.id = id;
    o.name = name;
    o.shape = shape;
    o.pose = Eigen::Isometry3d(Eigen::Translation3d(at));
    o.dims = dims;
    scene.push_back(o);
  };
  add(1, "ball", task::Obstacle::Shape::kSphere, {0.55, 0.0, 0.45}, {0.12, 0, 0});
  add(2, "pillar", task::Obstacle::Shape::kBox, {0.35, -0.45, 0.4}, {0.15, 0.15, 0.8});
  add(3, "post", task::Obstacle::Shape::kCylinder, {-0.35, 0.45, 0.4}, {0.07, 0.8, 0});
  add(4, "shelf", task::Obstacle::Shape::kBox, {0.45, 0.4, 0.75}, {0.3, 0.25, 0.04});
  add(5, "lamp", task::Obstacle::Shape::kSphere, {-0.2, -0.45, 0.95}, {0.1, 0, 0});
  return scene;
}

/// A configuration uniform in the joint limits that the checker accepts.
inline Eigen::VectorXd random_valid(CollisionChecker& checker, std::mt19937& rng) {
  const auto& model = checker.model();
  Eigen::VectorXd q(model.dof());
  for (;;) {
    for (int i = 0; i < model.dof(); ++i) {
      const auto& j = model.bodies[static_cast<std::size_t>(i)].joint;
      q[i] = std::uniform_real_distribution<double>(j.lower, j.upper)(rng);
    }
    if (checker.is_valid(q)) return q;
  }
}

/// `count` start/goal pairs from a reproducible random generator: both ends at least `clearance`
/// [m] from the obstacles and between links (no goal deep in a pocket, which would test the
/// sampler's luck rather than the pipeline), and a straight segment between them that collides (so
/// the planner has to go around something).
inline std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> queries(
    const model::Model& model, const std::vector<task::Obstacle>& obstacles, int count,
    std::uint32_t seed, double clearance = 0.03) {
  // The planner's default checker (1 cm), and one at the clearance (its allowed-collision
  // matrix sampled at the clearance too, or pairs always within it would never be free).
  CollisionChecker planning(model, {.margin = 0.01});
  CollisionChecker clear(model, {.margin = clearance, .acm_margin = clearance});
  planning.set_obstacles(obstacles);
  clear.set_obstacles(obstacles);
  std::mt19937 rng(seed);
  auto sample = [&] {
    for (;;) {
      Eigen::VectorXd q = random_valid(planning, rng);
      if (clear.is_valid(q)) return q;
    }
  };
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> out;
  while (static_cast<int>(out.size()) < count) {
    Eigen::VectorXd a = sample(), b = sample();
    if (planning.motion_valid(a, b)) continue;
    out.emplace_back(std::move(a), std::move(b));
  }
  return out;
}

}  // namespace arm::planner::testing
