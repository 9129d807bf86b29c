// Plant::step allocates nothing (plant.cpp: per-step workspaces are sized once), counted by
// interposing glibc's malloc family in this executable: operator new, Eigen's aligned_malloc and
// Bullet's btAlignedAlloc all end there. Every configuration of the plant, with friction rows and
// hard-stop rows active, on the Panda.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <vector>

#include "../model/test_support.hpp"
#include "arm/model/kinematics.hpp"
#include "arm/plant/plant.hpp"

// glibc's own entry points (the interposed functions below forward to them; the names are
// glibc's, hence reserved).
// NOLINTBEGIN(bugprone-reserved-identifier)
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t count, std::size_t size);
extern "C" void* __libc_realloc(void* p, std::size_t size);
extern "C" void* __libc_memalign(std::size_t alignment, std::size_t size);
// NOLINTEND(bugprone-reserved-identifier)

namespace {
std::atomic<long> g_allocations{0};
void counted() { g_allocations.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

extern "C" void* malloc(std::size_t size) {
  counted();
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t count, std::size_t size) {
  counted();
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* p, std::size_t size) {
  counted();
  return __libc_realloc(p, size);
}
extern "C" int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  counted();
  *out = __libc_memalign(alignment, size);
  return *out == nullptr ? ENOMEM : 0;
}
extern "C" void* aligned_alloc(std::size_t alignment, std::size_t size) {
  counted();
  return __libc_memalign(alignment, size);
}

namespace arm::plant {
namespace {

struct Configuration {
  const char* name;
  bool motors, flexible, friction;
  Integrator integrator = Integrator::kSemiImplicitEuler;
};

class StepAllocations : public ::testing::TestWithParam<Configuration> {};

// 500 steps from a posture beside joint 4's upper limit, pushed into it: the friction rows, the
// stop row and the exact re-solve all run.
TEST_P(StepAllocations, AStepAllocatesNothing) {
  const Configuration c = GetParam();
  const model::RobotDescription robot = model::testing::load_shipped("panda");
  PlantOptions o;
  o.motors = c.motors;
  o.flexible = c.flexible;
  o.friction = c.friction;
  o.integrator = c.integrator;
  const long at_start = g_allocations.load();
  Plant plant(robot, o);
  ASSERT_GT(g_allocations.load(), at_start);  // the counter sees the construction's allocations
  const int n = plant.dof();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  q[3] = robot.model.bodies[3].joint.upper - 1e-3;
  plant.set_state(q, Eigen::VectorXd::Zero(n));
  Input input{InputMode::kTorque, Eigen::VectorXd::Zero(n)};
  input.value[3] = 20.0;  // [N m] towards the upper limit
  input.value[6] = 1.0;   // [N m] against the wrist's friction
  const long before = g_allocations.load();
  for (int k = 0; k < 500; ++k) plant.step(input);
  const long during = g_allocations.load() - before;
  EXPECT_EQ(during, 0);
  EXPECT_GT(plant.truth().joint_flags[3] & joint_flag::kAtUpperLimit, 0);  // the stop row ran
}

// The contact rows too: the Panda's hand pressed down onto a box (the floor of a work cell),
// friction on, 500 steps with contact points in every one.
TEST(StepAllocationsWithContact, AStepWithContactRowsAllocatesNothing) {
  const model::RobotDescription robot = model::testing::load_shipped("panda");
  PlantOptions o;
  o.motors = false;
  o.friction = false;
  Plant plant(robot, o);
  const int n = plant.dof();
  Eigen::VectorXd q(n);
  q << 0.0, 0.3, 0.0, -2.0, 0.0, 2.3, 0.785;  // the hand pointing down in front of the base
  plant.set_state(q, Eigen::VectorXd::Zero(n));
  model::Data data(robot.model);
  // A slab 0.3 m square whose top face is 1 mm below the lowest shape point of the forearm and
  // hand (bodies 4 on), under that point (away from the base and the upper arm).
  double lowest = 1e9;
  Eigen::Vector2d under = Eigen::Vector2d::Zero();
  const auto& world_T_body = model::forward_kinematics(robot.model, data, q);
  for (int b = 4; b < n; ++b) {
    for (const model::Shape& s : robot.model.bodies[static_cast<std::size_t>(b)].collision) {
      const Eigen::Isometry3d pose = world_T_body[static_cast<std::size_t>(b)] * s.origin;
      const double az = std::abs(pose.linear()(2, 2));  // the shape's z axis, vertical part
      // The shape's extent below its centre: the Panda's shapes are spheres and cylinders.
      const double below = s.kind == model::Shape::Kind::kCylinder
                               ? az * s.size.y() / 2 + s.size.x() * std::sqrt(1.0 - az * az)
                               : s.size.x();
      if (pose.translation().z() - below < lowest) {
        lowest = pose.translation().z() - below;
        under = pose.translation().head<2>();
      }
    }
  }
  ContactObstacle slab;
  slab.id = 1;
  slab.shape.kind = model::Shape::Kind::kBox;
  slab.shape.size = Eigen::Vector3d(0.3, 0.3, 0.1);
  slab.shape.origin.translation() = Eigen::Vector3d(under.x(), under.y(), lowest - 0.001 - 0.05);
  plant.set_obstacles({slab});
  Input input{InputMode::kTorque, Eigen::VectorXd::Zero(n)};  // gravity alone presses it down
  long with_contacts = 0;
  const long before = g_allocations.load();
  for (int k = 0; k < 500; ++k) {
    plant.step(input);
    with_contacts += plant.contacts().empty() ? 0 : 1;
  }
  const long during = g_allocations.load() - before;
  EXPECT_EQ(during, 0);
  EXPECT_GT(with_contacts, 400) << "the arm rests on the slab";
}

// The plant node sets the obstacles of every objective it takes (re-sends included): the same
// list again must cost a step nothing, and a step after a change allocates nothing either.
TEST(StepAllocationsWithContact, SettingTheSameObstaclesAgainAllocatesNothing) {
  const model::RobotDescription robot = model::testing::load_shipped("panda");
  PlantOptions o;
  o.motors = false;
  o.friction = false;
  Plant plant(robot, o);
  const int n = plant.dof();
  ContactObstacle wall;
  wall.id = 3;
  wall.name = "wall";
  wall.shape.kind = model::Shape::Kind::kBox;
  wall.shape.size = Eigen::Vector3d(0.4, 0.04, 0.6);
  wall.shape.origin.translation() = Eigen::Vector3d(0.6, 0.0, 0.3);
  const std::vector<ContactObstacle> world{wall};
  ASSERT_TRUE(plant.set_obstacles(world));
  Input input{InputMode::kTorque, Eigen::VectorXd::Zero(n)};
  plant.step(input);
  const long before = g_allocations.load();
  for (int k = 0; k < 100; ++k) {
    EXPECT_FALSE(plant.set_obstacles(world));
    plant.step(input);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Plant, StepAllocations,
    ::testing::Values(Configuration{"defaults", true, true, true},
                      Configuration{"rigid_gear_friction", true, false, true},
                      Configuration{"rigid_gear", true, false, false},
                      Configuration{"rigid_arm_friction", false, false, true},
                      Configuration{"rigid_arm", false, false, false},
                      Configuration{"defaults_rk4", true, true, true, Integrator::kRk4},
                      Configuration{"rigid_arm_rk4", false, false, false, Integrator::kRk4}),
    [](const ::testing::TestParamInfo<Configuration>& param) { return param.param.name; });

}  // namespace
}  // namespace arm::plant
