// The collision checker against closed forms: spheres and boxes at known distances from a
// link's shape, the margin, self-collision at a folded configuration, the allowed-collision
// matrix and the certified motion check.
#include "arm/planner/collision_checker.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "arm/model/data.hpp"
#include "arm/model/kinematics.hpp"
#include "motion_scene.hpp"
#include "test_support.hpp"

namespace arm::planner {
namespace {

using model::testing::load_shipped;

task::Obstacle sphere_at(const Eigen::Vector3d& at, double radius, int id = 7) {
  task::Obstacle o;
  o.id = id;
  o.name = "probe";
  o.shape = task::Obstacle::Shape::kSphere;
  o.pose = Eigen::Isometry3d(Eigen::Translation3d(at));
  o.dims = {radius, 0, 0};
  return o;
}

// A one-joint arm whose link carries a single sphere of radius 0.1 m at x = 0.5 m.
model::Model one_sphere_arm() {
  model::Model m;
  m.name = std::string("probe_arm");
  model::Body body;
  body.name = std::string("link");
  body.joint.name = std::string("joint");
  body.joint.axis = Eigen::Vector3d::UnitZ();
  body.joint.lower = -3.0;
  body.joint.upper = 3.0;
  body.joint.velocity_limit = 1.0;
  body.inertial.mass = 1.0;
  body.inertial.inertia_com = Eigen::Matrix3d::Identity() * 0.01;
  model::Shape s;
  s.kind = model::Shape::Kind::kSphere;
  s.size = {0.1, 0, 0};
  s.origin = Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.0, 0.0));
  body.collision.push_back(s);
  m.bodies.push_back(body);
  model::Frame f;
  f.name = std::string("link");
  f.body = 0;
  m.frames.push_back(f);
  return m;
}

TEST(CollisionChecker, SphereAgainstSphereAtTheMarginClosedForm) {
  const model::Model m = one_sphere_arm();
  const double margin = 0.02;
  CollisionChecker checker(m, {.margin = margin});
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(1);
  // Surface distance between the spheres: |c1 - c2| - 0.1 - 0.05.
  for (const double gap : {-0.05, 0.0, 0.5 * margin, margin - 1e-4}) {
    checker.set_obstacles({sphere_at({0.5 + 0.15 + gap, 0.0, 0.0}, 0.05)});
    EXPECT_TRUE(checker.in_collision(q)) << "gap " << gap;
  }
  for (const double gap : {margin + 1e-4, 0.1}) {
    checker.set_obstacles({sphere_at({0.5 + 0.15 + gap, 0.0, 0.0}, 0.05)});
    EXPECT_FALSE(checker.in_collision(q)) << "gap " << gap;
  }
  // Rotating the joint by 90 degrees carries the link sphere to (0, 0.5, 0).
  checker.set_obstacles({sphere_at({0.0, 0.5 + 0.15 + 0.5 * margin, 0.0}, 0.05)});
  EXPECT_FALSE(checker.in_collision(q));
  EXPECT_TRUE(checker.in_collision(Eigen::VectorXd::Constant(1, M_PI / 2)));
}

TEST(CollisionChecker, SphereAgainstBoxFaceAndZeroMargin) {
  const model::Model m = one_sphere_arm();
  CollisionChecker checker(m, {.margin = 0.0});
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(1);
  task::Obstacle box;
  box.name = "wall";
  box.shape = task::Obstacle::Shape::kBox;
  box.dims = {0.2, 1.0, 1.0};  // face at x = centre - 0.1
  for (const double gap : {-1e-3, 1e-3}) {
    box.pose = Eigen::Isometry3d(Eigen::Translation3d(0.6 + 0.1 + gap, 0.0, 0.0));
    checker.set_obstacles({box});
    EXPECT_EQ(checker.in_collision(q), gap < 0) << "gap " << gap;
  }
}

TEST(CollisionChecker, PandaFlangeSphereAtItsKnownPosition) {
  const model::Model m = load_shipped("panda").model;
  const double margin = 0.01;
  CollisionChecker checker(m, {.margin = margin});
  Eigen::VectorXd q(7);
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  model::Data data(m);
  const Eigen::Isometry3d link7 = model::forward_kinematics(m, data, q)[6];
  // link7's outermost shape is a sphere of radius 0.04 at z = 0.08 in its frame (panda.urdf);
  // along +z past it nothing else of the arm is near.
  const Eigen::Vector3d tip = link7 * Eigen::Vector3d(0.0, 0.0, 0.08);
  const Eigen::Vector3d out = link7.linear() * Eigen::Vector3d::UnitZ();
  checker.set_obstacles({});
  ASSERT_FALSE(checker.in_collision(q)) << "the ready pose must be free";
  checker.set_obstacles({sphere_at(tip, 0.03)});
  const auto hit = checker.first_collision(q);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->first == "link7" || hit->second == "link7", true)
      << hit->first << " / " << hit->second;
  checker.set_obstacles({sphere_at(tip + out * (0.04 + 0.03 + 0.5 * margin), 0.03)});
  EXPECT_TRUE(checker.in_collision(q)) << "inside the margin";
  checker.set_obstacles({sphere_at(tip + out * (0.04 + 0.03 + margin + 1e-3), 0.03)});
  EXPECT_FALSE(checker.in_collision(q)) << "moved away by more than the margin";
}

TEST(CollisionChecker, PandaSelfCollisionWhenFolded) {
  const model::Model m = load_shipped("panda").model;
  CollisionChecker checker(m, {.margin = 0.0});
  // Shoulder forward (joint 2 at 1 rad), elbow folded (joint 4 at -3 rad), wrist bent (joint 6
  // at 1.5 rad): the hand comes back onto the column of link 1 and the base.
  Eigen::VectorXd folded(7);
  folded << 0.0, 1.0, 0.0, -3.0, 0.0, 1.5, 0.0;
  const auto hit = checker.first_collision(folded);
  ASSERT_TRUE(hit.has_value());
  EXPECT_TRUE(hit->first == "link7" || hit->second == "link7") << hit->first << " " << hit->second;
  const std::string other = hit->first == "link7" ? hit->second : hit->first;
  EXPECT_TRUE(other == "link1" || other.rfind("base", 0) == 0) << other;
  Eigen::VectorXd ready(7);
  ready << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  EXPECT_FALSE(checker.in_collision(ready));
}

TEST(CollisionChecker, AllowedCollisionMatrixHoldsAdjacentPairs) {
  const model::Model m = load_shipped("panda").model;
  CollisionChecker checker(m, {.margin = 0.01});
  int adjacent = 0;
  for (const auto& [a, b] : checker.excluded_pairs()) {
    if (b >= 0 && m.bodies[static_cast<std::size_t>(b)].parent == a) ++adjacent;
  }
  EXPECT_EQ(adjacent, m.dof());
  for (const auto& line : checker.excluded_pair_descriptions())
    std::cout << "excluded: " << line << "\n";
}

TEST(CollisionChecker, JointLimits) {
  const model::Model m = load_shipped("panda").model;
  CollisionChecker checker(m);
  Eigen::VectorXd q(7);
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  EXPECT_FALSE(checker.limit_violation(q).has_value());
  q[3] = 0.0;  // joint4's upper limit is -0.0698
  const auto bad = checker.limit_violation(q);
  ASSERT_TRUE(bad.has_value());
  EXPECT_NE(bad->find("joint4"), std::string::npos) << *bad;
  EXPECT_FALSE(checker.is_valid(q));
}

// The certified motion check against dense sampling at zero margin: every segment it accepts
// is free at every one of 2000 interpolated states (the bound is conservative).
TEST(CollisionChecker, MotionCheckIsConservative) {
  const model::Model m = load_shipped("panda").model;
  const double margin = 0.01;
  CollisionChecker checker(m, {.margin = margin});
  CollisionChecker audit(m, {.margin = 0.0, .acm_margin = margin});
  checker.set_obstacles(testing::panda_scene());
  audit.set_obstacles(testing::panda_scene());
  std::mt19937 rng(5);
  int accepted = 0;
  for (int k = 0; k < 60; ++k) {
    const Eigen::VectorXd a = testing::random_valid(checker, rng);
    const Eigen::VectorXd b = a + 0.6 * (testing::random_valid(checker, rng) - a);
    if (!checker.motion_valid(a, b)) continue;
    ++accepted;
    for (int s = 0; s <= 2000; ++s) {
      const Eigen::VectorXd q = a + (s / 2000.0) * (b - a);
      ASSERT_FALSE(audit.in_collision(q)) << "segment " << k << " sample " << s;
    }
  }
  EXPECT_GT(accepted, 10);
}

}  // namespace
}  // namespace arm::planner
