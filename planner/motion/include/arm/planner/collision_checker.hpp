// Collision checking of the arm's link shapes (the model's collision shapes: primitives and the
// convex hulls of mesh links, the same ones the plant's model carries) against obstacles and
// against themselves, with Bullet's collision detection, plus joint-limit checks and a certified
// check of straight joint-space motions. No Bullet type appears here (Bullet is built in double
// precision inside).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "arm/model/model.hpp"
#include "arm/task/obstacle.hpp"

namespace arm::planner {

struct CollisionCheckerOptions {
  /// [m] Required clearance: a configuration is in collision when a link shape comes closer
  /// than `margin` to an obstacle or to another (checked) link. 0 is plain intersection.
  double margin = 0.01;
  /// [m] Clearance at which the allowed-collision matrix is sampled; negative: `margin`. A
  /// checker that must agree with a planning checker on which pairs are checked (e.g. a
  /// zero-margin audit of a planned path) passes the planning margin here.
  double acm_margin = -1.0;
  /// Configurations sampled uniformly in the joint limits to find link pairs that touch at every
  /// configuration (the allowed-collision matrix, as MoveIt's setup assistant builds it).
  int acm_samples = 1000;
  std::uint32_t acm_seed = 1;
};

/// Two things that touch: link, base or obstacle names.
struct CollisionPair {
  std::string first, second;
};

/// One checker per thread (thread-compatible, not thread-safe): every check writes the Bullet
/// objects' poses and the pairs' contact manifolds. A check allocates nothing: the pairs, their
/// Bullet algorithms and manifolds are made at construction and by set_obstacles.
class CollisionChecker {
 public:
  explicit CollisionChecker(const model::Model& model, CollisionCheckerOptions options = {});
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  /// Replaces the obstacles (poses in the base frame). Throws std::invalid_argument for a
  /// non-positive or non-finite size, naming the obstacle.
  void set_obstacles(const std::vector<task::Obstacle>& obstacles);
  [[nodiscard]] const std::vector<task::Obstacle>& obstacles() const;

  /// True when some checked pair is closer than the margin at q (no joint-limit check).
  bool in_collision(const Eigen::VectorXd& q);
  /// The first colliding pair at q, by name, or nothing.
  std::optional<CollisionPair> first_collision(const Eigen::VectorXd& q);

  /// The first joint outside its limits by more than `tolerance`, described, or nothing.
  [[nodiscard]] std::optional<std::string> limit_violation(const Eigen::VectorXd& q,
                                                           double tolerance = 0.0) const;
  /// Within the joint limits and not in collision.
  bool is_valid(const Eigen::VectorXd& q);

  /// A bound on how far any point of any (inflated) link shape moves along the straight
  /// joint-space segment q0 -> q1: sum_i r_i |q1_i - q0_i| [m], r_i from the kinematic chain.
  [[nodiscard]] double displacement_bound(const Eigen::VectorXd& q0,
                                          const Eigen::VectorXd& q1) const;
  /// [m per rad or m per m] the r_i of displacement_bound.
  [[nodiscard]] const Eigen::VectorXd& motion_radii() const { return radii_; }
  /// [m] Largest point displacement between two checked states of motion_valid: 1.5 x the
  /// margin (5 mm when the margin is 0, which is then not a guarantee).
  [[nodiscard]] double motion_step() const;

  /// Checks the straight segment q0 -> q1 (q0 assumed valid): q1 first, then states spaced so
  /// that no point moves more than motion_step() between two checks, coarse to fine. With a
  /// margin m > 0 every state of a segment that passes keeps links at least m/4 from obstacles
  /// and from each other (every state is within half a step of a checked one). On failure
  /// `last_valid` (if given) is the fraction of the segment up to the last state known valid before
  /// the first failure in segment order.
  bool motion_valid(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                    double* last_valid = nullptr);

  /// Link pairs never checked against each other: parent-child and always-touching (index -1 is
  /// the base, otherwise a body index), with names, e.g. "link1-link2 (adjacent)".
  [[nodiscard]] const std::vector<std::pair<int, int>>& excluded_pairs() const;
  [[nodiscard]] std::vector<std::string> excluded_pair_descriptions() const;

  [[nodiscard]] const model::Model& model() const { return model_; }
  [[nodiscard]] double margin() const { return options_.margin; }
  /// Number of configurations checked since construction (for benchmarks).
  [[nodiscard]] std::uint64_t num_checks() const { return num_checks_; }

 private:
  struct Impl;
  model::Model model_;
  CollisionCheckerOptions options_;
  Eigen::VectorXd radii_;
  Eigen::VectorXd scratch_;
  std::uint64_t num_checks_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arm::planner
