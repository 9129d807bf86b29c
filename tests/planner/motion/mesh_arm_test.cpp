// Mesh links in collision checking, control points and planning, on the meshed arm the test
// writes (tests/support/mesh_arm.hpp: planar_2link with its collision boxes as box meshes):
// the Bullet hull of a box mesh is as far from a sphere as the box (against the exact distance),
// the collision checker of the meshed arm is sandwiched between planar_2link's checkers at a
// slightly smaller and larger margin, the control points cover every hull vertex, and the
// planner takes the meshed arm around an obstacle that the straight joint path hits, which the
// in-process closed loop (plant and computed torque) then follows without touching it.
#include "mesh_arm.hpp"

#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>
#include <BulletCollision/btBulletCollisionCommon.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <random>

#include "../../controller/closed_loop.hpp"
#include "arm/controller/reference_trajectory.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/bullet_shape.hpp"
#include "arm/model/loaders.hpp"
#include "arm/planner/collision_checker.hpp"
#include "arm/planner/motion_planner.hpp"
#include "arm/task/objective.hpp"
#include "temp_path.hpp"
#include "test_support.hpp"

namespace arm::planner {
namespace {

namespace fs = std::filesystem;

class MeshArmPlanning : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(test::unique_temp_path("mesh_arm_planning"));
    fs::remove_all(*root_);
    robot_ =
        new model::RobotDescription(model::load_robot(test::write_mesh_arm(*root_).string(), {}));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete robot_;
    delete root_;
  }
  static fs::path* root_;
  static model::RobotDescription* robot_;
};
fs::path* MeshArmPlanning::root_ = nullptr;
model::RobotDescription* MeshArmPlanning::robot_ = nullptr;

// Distance [m] between two convex Bullet shapes (margins included), by Bullet's GJK.
double gjk_distance(const btCollisionShape& a, const btTransform& ta, const btCollisionShape& b,
                    const btTransform& tb) {
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btGjkPairDetector gjk(static_cast<const btConvexShape*>(&a),
                        static_cast<const btConvexShape*>(&b), &simplex, &epa);
  btGjkPairDetector::ClosestPointInput input;
  input.m_transformA = ta;
  input.m_transformB = tb;
  btPointCollector out;
  gjk.getClosestPoints(input, out, nullptr);
  return out.m_distance;
}

// make_bullet_shape of link 1's collision mesh (its hull: the 8 corners of a 6 x 6 x 32 cm box)
// and of the box primitive, each inflated, against a sphere of 2 cm at 400 random places 1 mm to
// 10 cm outside: both match the exact distance |p - clamp(p)| - r - inflate. Tolerance: 1e-5 m
// at inflate 5 mm (Bullet's GJK stops at a relative squared-distance change of 1e-12, float32
// mesh coordinates add 1e-8 m); at inflate 0 the hull carries Bullet's minimum margin
// (kMinBulletMargin = 1e-4 m) and the box keeps its size with edges rounded by it, so 1e-4 m
// more. Measured: printed.
TEST_F(MeshArmPlanning, TheHullOfABoxMeshIsAsFarFromASphereAsTheBox) {
  const model::Shape& hull = robot_->model.bodies[0].collision.at(0);
  const test::MeshArmBoxes b;
  const Eigen::Vector3d centre = 0.5 * (b.link1_lo + b.link1_hi);
  const Eigen::Vector3d half = 0.5 * (b.link1_hi - b.link1_lo);
  model::Shape box;
  box.kind = model::Shape::Kind::kBox;
  box.size = 2 * half;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> gap(0.001, 0.1);
  const double r = 0.02;
  const btSphereShape sphere(r);
  for (const double inflate : {0.005, 0.0}) {
    const auto hull_shape = model::make_bullet_shape(hull, inflate);
    const auto box_shape = model::make_bullet_shape(box, inflate);
    const double tol = inflate > 0.0 ? 1e-5 : 1e-5 + model::kMinBulletMargin;
    double worst_hull = 0.0, worst_box = 0.0;
    for (int k = 0; k < 400; ++k) {
      // A point at `gap` outside the box, in a random direction from the box centre.
      const Eigen::Vector3d dir =
          Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      const double want_gap = gap(rng);
      double lo = 0.0, hi = 1.0;  // bisect the ray for the point at want_gap + r + inflate
      auto exact = [&](const Eigen::Vector3d& p) {
        return (p - p.cwiseMax(-half).cwiseMin(half)).norm() - r - inflate;
      };
      for (int i = 0; i < 100; ++i) {
        const double mid = 0.5 * (lo + hi);
        (exact(mid * dir) < want_gap ? lo : hi) = mid;
      }
      const Eigen::Vector3d p = lo * dir;
      const double d = exact(p);
      const btTransform at(btQuaternion::getIdentity(),
                           btVector3(p.x() + centre.x(), p.y() + centre.y(), p.z() + centre.z()));
      const btTransform box_at(btQuaternion::getIdentity(),
                               btVector3(centre.x(), centre.y(), centre.z()));
      worst_hull =
          std::max(worst_hull,
                   std::abs(gjk_distance(*hull_shape, btTransform::getIdentity(), sphere, at) - d));
      worst_box = std::max(worst_box, std::abs(gjk_distance(*box_shape, box_at, sphere, at) - d));
    }
    std::cout << "inflate " << inflate << " m: max |distance - exact| hull " << worst_hull
              << " m, box " << worst_box << " m (tolerance " << tol << " m)\n";
    EXPECT_LT(worst_hull, tol) << "inflate " << inflate;
    EXPECT_LT(worst_box, tol) << "inflate " << inflate;
  }
}

// 3000 random configurations among random spheres and cylinders near the arm: whatever
// planar_2link's checker (the same boxes as primitives) says at margin m + delta (free) or
// m - delta (collision), the meshed arm's checker says the same at margin m. delta = 2e-4 m:
// Bullet's minimum margin (1e-4 m, below which a hull grows and a box's edges round) and
// GJK/EPA's precision (well below 1e-5 m). Both outcomes occur often, so the check is not
// vacuous. No box obstacles: for a box against a box Bullet's dispatcher picks its box-box
// detector, which takes the inflated boxes with sharp corners (up to (sqrt(3) - 1) x the
// inflation larger than the Minkowski sum at a corner), so the primitive arm there reports
// collisions at clearances down to about 8.6 mm of a 1 cm margin that the hull (exact, as the
// test above shows) does not.
TEST_F(MeshArmPlanning, CollisionCheckerAgreesWithThePrimitiveArmWithinTheMarginTolerance) {
  const model::RobotDescription boxes = model::testing::load_shipped("planar_2link");
  constexpr double kMargin = 0.01, kDelta = 2e-4;
  auto checker = [](const model::Model& m, double margin) {
    return CollisionChecker(m, {.margin = margin, .acm_margin = kMargin});
  };
  CollisionChecker mesh = checker(robot_->model, kMargin);
  CollisionChecker loose = checker(boxes.model, kMargin + kDelta);
  CollisionChecker tight = checker(boxes.model, kMargin - kDelta);
  EXPECT_EQ(mesh.excluded_pairs(), loose.excluded_pairs());
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int collisions = 0, free = 0;
  for (int scene = 0; scene < 30; ++scene) {
    std::vector<task::Obstacle> obstacles;
    for (int j = 0; j < 3; ++j) {
      task::Obstacle o;
      o.id = j + 1;
      o.name = "o" + std::to_string(j);
      o.shape = j == 0 ? task::Obstacle::Shape::kSphere : task::Obstacle::Shape::kCylinder;
      o.dims = j == 0 ? Eigen::Vector3d(0.03 + 0.03 * std::abs(unit(rng)), 0, 0)
                      : Eigen::Vector3d(0.03 + 0.03 * std::abs(unit(rng)),
                                        0.05 + 0.1 * std::abs(unit(rng)), 0);
      o.pose.translation() =
          Eigen::Vector3d(0.05 * unit(rng), 0.5 * unit(rng), 0.6 + 0.5 * unit(rng));
      o.pose.linear() =
          Eigen::AngleAxisd(M_PI * unit(rng), Eigen::Vector3d::UnitX()).toRotationMatrix();
      obstacles.push_back(o);
    }
    mesh.set_obstacles(obstacles);
    loose.set_obstacles(obstacles);
    tight.set_obstacles(obstacles);
    for (int k = 0; k < 100; ++k) {
      const Eigen::VectorXd q = M_PI * Eigen::VectorXd::NullaryExpr(2, [&] { return unit(rng); });
      const bool hit = mesh.in_collision(q);
      if (!loose.in_collision(q)) {
        EXPECT_FALSE(hit) << "q " << q.transpose() << ", scene " << scene;
      }
      if (tight.in_collision(q)) {
        EXPECT_TRUE(hit) << "q " << q.transpose() << ", scene " << scene;
      }
      (hit ? collisions : free) += 1;
    }
  }
  std::cout << "meshed arm: " << collisions << " configurations in collision, " << free
            << " free\n";
  EXPECT_GT(collisions, 300);
  EXPECT_GT(free, 300);
}

// Every hull vertex of every link is inside one of its body's control spheres (checked against
// the spheres, not the covering rule). Tolerance 1e-12 m: round-off of the sphere offsets.
TEST_F(MeshArmPlanning, ControlPointsCoverEveryHullVertex) {
  const auto points = task::control_points(robot_->model, 0.05);
  for (int b = 0; b < robot_->model.dof(); ++b) {
    for (const auto& shape : robot_->model.bodies[static_cast<std::size_t>(b)].collision) {
      ASSERT_EQ(shape.kind, model::Shape::Kind::kMesh);
      for (const auto& v : shape.vertices) {
        const Eigen::Vector3d x = shape.origin * v;
        double best = 1e9;
        for (const auto& p : points) {
          if (p.body == b) best = std::min(best, (x - p.offset).norm() - p.radius);
        }
        EXPECT_LE(best, 1e-12) << "body " << b << " vertex " << x.transpose();
      }
    }
  }
}

// From q = (-1.2, 0) to (1.2, 0) the arm swings through hanging straight down, where a sphere
// (r = 5 cm, 10 cm above the base frame's origin, in link 2's plane x = 7 cm) sits: the
// straight joint path hits it.
// RRTConnect finds a path (the elbow folds as the arm passes), and computed torque (eq. 32, kp
// 100 1/s^2, kd 20 1/s as supervisor_wall_panda) on the rigid plant follows it: every executed
// state is collision-free with margin 0 (the plan keeps 1 cm; tracking errors of about 1e-4
// rad move a point of the 0.56 m arm by well under that), the elbow really folds (|q2| > 0.3
// rad somewhere) and the arm ends within 1e-3 rad of the goal (the remaining error after 1 s
// of settling decays as exp(-10 t)).
TEST_F(MeshArmPlanning, PlansAroundAnObstacleAndTheClosedLoopFollowsWithoutTouchingIt) {
  const model::Model& m = robot_->model;
  task::Obstacle ball;
  ball.id = 1;
  ball.name = "ball";
  ball.shape = task::Obstacle::Shape::kSphere;
  ball.dims = Eigen::Vector3d(0.05, 0, 0);
  ball.pose.translation() = Eigen::Vector3d(0.07, 0.0, 0.1);
  const Eigen::Vector2d start(-1.2, 0.0), goal(1.2, 0.0);
  CollisionChecker audit(m, {.margin = 0.0, .acm_margin = 0.01});
  audit.set_obstacles({ball});
  ASSERT_FALSE(audit.in_collision(Eigen::VectorXd(start)));
  ASSERT_TRUE(audit.in_collision(Eigen::Vector2d(0.0, 0.0))) << "the straight path must hit it";

  MotionPlanner planner(m, MotionPlannerOptions{});
  PlanRequest request;
  request.planner = "RRTConnect";
  request.q_start = start;
  request.q_goal = goal;
  request.obstacles = {ball};
  request.time_limit = 60.0;  // a bound on a hang (sanitizers, a busy machine), not a speed
  request.seed = 1;
  const PlanOutcome out = planner.plan(request);
  ASSERT_EQ(out.result, PlanResult::kSuccess) << out.reason;

  std::vector<controller::TrajectoryKnot> knots;
  for (const auto& k : out.trajectory) knots.push_back({k.t, k.q, k.qd, k.qdd});
  auto law = controller::default_registry().create("computed_torque");
  controller::ControlContext context;
  context.model = m;
  context.robot_model = m;
  context.dt = controller::testing::rigid_plant_options().dt;
  const auto configured = law->configure(context, {{"kp", {100.0}}, {"kd", {20.0}}});
  ASSERT_TRUE(configured.ok) << configured.reason;
  plant::Plant plant(*robot_, controller::testing::rigid_plant_options());
  plant.set_state(Eigen::VectorXd(start), Eigen::VectorXd::Zero(2));
  const double duration = out.trajectory_duration + 1.0;
  const auto trace = controller::testing::run_closed_loop(
      plant, *law,
      [&](double t) {
        return controller::sample_trajectory(knots, controller::Interpolation::kCubic,
                                             std::min(t, out.trajectory_duration));
      },
      duration);
  double folded = 0.0, worst_error = 0.0;
  for (std::size_t k = 0; k < trace.q.size(); ++k) {
    folded = std::max(folded, std::abs(trace.q[k][1]));
    worst_error = std::max(worst_error, trace.error[k].cwiseAbs().maxCoeff());
    if (auto hit = audit.first_collision(trace.q[k])) {
      ADD_FAILURE() << "t " << trace.t[k] << ": " << hit->first << " touches " << hit->second;
      break;
    }
  }
  std::cout << "plan: " << out.num_waypoints << " waypoints, " << out.trajectory_duration
            << " s; executed: max |q2| " << folded << " rad, max tracking error " << worst_error
            << " rad, final |q - goal| " << (trace.q.back() - goal).cwiseAbs().maxCoeff()
            << " rad\n";
  EXPECT_GT(folded, 0.3);
  EXPECT_LT((trace.q.back() - goal).cwiseAbs().maxCoeff(), 1e-3);
}

}  // namespace
}  // namespace arm::planner
