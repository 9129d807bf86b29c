// Plant::step allocates nothing (plant.cpp: per-step workspaces are sized once), counted by
// interposing glibc's malloc family in this executable: operator new, Eigen's aligned_malloc and
// Bullet's btAlignedAlloc all end there. Every configuration of the plant, with friction rows and
// hard-stop rows active, on the Panda.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <atomic>
#include <cerrno>
#include <cstddef>

#include "../model/test_support.hpp"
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
