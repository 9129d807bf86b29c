// The plant's collision world (internal): the arm's link shapes (model::Shape, URDF <collision>)
// and the world's fixed obstacles as Bullet collision objects, and Bullet's narrow phase between
// them (GJK/EPA and its special cases for spheres and sphere-box). No btCollisionWorld and no
// broad phase: a step places the link shapes at the step's joint positions (the model library's
// forward kinematics), skips pairs whose bounding spheres are farther apart than the contact
// distance, and runs each remaining pair's Bullet algorithm once (as the planner's
// CollisionChecker does). Each point closer than the contact distance is a ContactPoint: the
// points on both shapes, Bullet's normal and signed distance. The plant turns them into rows of
// its velocity-level solve (plant.cpp).
//
// Pairs never checked: parent and child (their shapes meet at the joint by construction), and
// link pairs and link-obstacle pairs whose shapes overlap in every one of kAcmSamples random
// configurations within the joint limits (the allowed-collision matrix of MoveIt's setup
// assistant and of the planner's CollisionChecker, here for the unscaled shapes; an obstacle
// around a joint axis could never be pushed off the link).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "arm/model/data.hpp"
#include "arm/model/model.hpp"
#include "arm/plant/plant_options.hpp"

class btCollisionShape;

namespace arm::plant::detail {

/// One point pair of two shapes closer than the contact distance.
struct ContactPoint {
  int link = 0;         ///< body carrying side A
  int other_link = -1;  ///< body carrying side B when it is a link, else -1
  int obstacle = -1;    ///< index of the obstacle on side B, else -1 (both -1: the base's shapes)
  Eigen::Vector3d on_link = Eigen::Vector3d::Zero();   ///< [m] point on A, base frame
  Eigen::Vector3d on_other = Eigen::Vector3d::Zero();  ///< [m] point on B, base frame
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit, base frame, from B towards A
  double distance = 0.0;  ///< [m] signed: < 0 the shapes overlap by -distance
};

class ContactWorld {
 public:
  /// The contact points a step keeps at most (the deepest).
  static constexpr int kMaxContacts = 32;
  /// Random configurations that decide which link pairs always overlap (the planner's count).
  static constexpr int kAcmSamples = 1000;

  /// The link shapes of `model`; link pairs only with `options.self_collision`; no obstacles.
  ContactWorld(const model::Model& model, const ContactOptions& options);
  ~ContactWorld();
  ContactWorld(const ContactWorld&) = delete;
  ContactWorld& operator=(const ContactWorld&) = delete;

  /// Replaces the obstacles (validated by the caller).
  void set_obstacles(const std::vector<ContactObstacle>& obstacles);

  /// True when there is no pair to check (no shapes, or nothing they could touch).
  [[nodiscard]] bool empty() const;

  /// Places the link shapes at q (forward kinematics of `model` into data()) and returns every
  /// point pair closer than the contact distance, at most kMaxContacts (the deepest), deepest
  /// first. Allocates nothing.
  const std::vector<ContactPoint>& detect(const model::Model& model, const Eigen::VectorXd& q);

  /// The kinematics of the last detect (data().world_T_body for model::point_jacobian).
  [[nodiscard]] const model::Data& data() const;

  /// The pairs never checked, as "name-name (reason)": link pairs, then link-obstacle pairs.
  [[nodiscard]] const std::vector<std::string>& excluded_pairs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arm::plant::detail
