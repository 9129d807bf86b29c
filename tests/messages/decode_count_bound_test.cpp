// Every array count a received message claims is bounded by the bytes that follow it before
// lcm-gen's decode() allocates (messages/harden_generated.cmake), for every message type. Each
// valid seed of the fuzz corpus (tests/fuzz/corpus/msg_<type>/) is corrupted at every byte offset
// with the counts 2^31 - 1, 2^30, -1 and -2^31 (big-endian int32), decoded, and the largest single
// allocation during that decode is recorded by this executable's operator new. Without the
// bound, a 258-byte state claiming 2^31 - 1 joints asks for that many strings (64 GiB) at once.
// Bound: a count can be at most the packet's size, and the largest element type here is a
// reference_knot_t or an objective_term_t (sizeof <= 256 bytes, checked below), so no request
// may exceed 256 x the packet size + 64 KiB (the string and vector growth of a valid decode).
// Requests above 256 MiB are refused with std::bad_alloc without allocating, so the test also
// cannot exhaust the machine when the bound is missing. Against the unpatched headers the test
// fails for each of the 13 types with an array (a state: 64 GiB asked); the 6 without arrays are
// listed so that an array added to them is covered. (Not in the sanitized build: the sanitizers
// replace operator new themselves.)
#include <gtest/gtest.h>

#include <algorithm>
#include <arm_msgs/arm_command_t.hpp>
#include <arm_msgs/arm_directory_t.hpp>
#include <arm_msgs/arm_state_t.hpp>
#include <arm_msgs/contact_t.hpp>
#include <arm_msgs/controller_select_t.hpp>
#include <arm_msgs/controller_status_t.hpp>
#include <arm_msgs/lyapunov_report_t.hpp>
#include <arm_msgs/objective_term_t.hpp>
#include <arm_msgs/obstacle_t.hpp>
#include <arm_msgs/parameter_estimate_t.hpp>
#include <arm_msgs/plan_status_t.hpp>
#include <arm_msgs/planner_request_t.hpp>
#include <arm_msgs/plant_payload_t.hpp>
#include <arm_msgs/provenance_t.hpp>
#include <arm_msgs/reference_knot_t.hpp>
#include <arm_msgs/reference_trajectory_t.hpp>
#include <arm_msgs/refusal_t.hpp>
#include <arm_msgs/sim_control_t.hpp>
#include <arm_msgs/stall_event_t.hpp>
#include <arm_msgs/supervisor_event_t.hpp>
#include <arm_msgs/task_objective_t.hpp>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <new>
#include <string>
#include <vector>

#include "arm/messages/decode.hpp"

namespace {

std::atomic<std::size_t> g_largest{0};
constexpr std::size_t kRefuseAbove = std::size_t{256} << 20;

void* counted_alloc(std::size_t n) {
  std::size_t seen = g_largest.load(std::memory_order_relaxed);
  while (n > seen && !g_largest.compare_exchange_weak(seen, n, std::memory_order_relaxed)) {
  }
  if (n > kRefuseAbove) throw std::bad_alloc();
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

static_assert(sizeof(arm_msgs::reference_knot_t) <= 256 &&
                  sizeof(arm_msgs::objective_term_t) <= 256 &&
                  sizeof(arm_msgs::obstacle_t) <= 256 && sizeof(arm_msgs::contact_t) <= 256 &&
                  sizeof(std::string) <= 256,
              "an element type grew past the test's bound: raise it");

std::vector<std::vector<char>> corpus(const std::string& type) {
  std::vector<std::vector<char>> out;
  const std::filesystem::path dir = std::filesystem::path(ARM_FUZZ_CORPUS_DIR) / ("msg_" + type);
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    out.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return out;
}

template <typename T>
void check_every_count(const std::string& type) {
  const auto seeds = corpus(type);
  ASSERT_FALSE(seeds.empty()) << "no corpus for " << type;
  int decodes = 0;
  int valid = 0;
  for (const auto& seed : seeds) {
    // Only seeds that decode: the corpus also holds the fuzzers' malformed reproducers.
    if (!arm::messages::decode<T>(seed.data(), static_cast<int>(seed.size()))) continue;
    ++valid;
    const std::size_t bound = 256 * seed.size() + 65536;
    for (std::size_t k = 8; k + 4 <= seed.size(); ++k) {
      for (const std::uint32_t count : {0x7fffffffU, 0x40000000U, 0xffffffffU, 0x80000000U}) {
        std::vector<char> bad = seed;
        for (int b = 0; b < 4; ++b) bad[k + b] = static_cast<char>((count >> (24 - 8 * b)) & 0xff);
        g_largest = 0;
        (void)arm::messages::decode<T>(bad.data(), static_cast<int>(bad.size()));
        ++decodes;
        ASSERT_LE(g_largest.load(), bound)
            << type << ": count " << count << " at byte " << k << " of " << seed.size()
            << " made decode() ask for " << g_largest.load() << " bytes at once";
      }
    }
  }
  EXPECT_GT(valid, 0) << "no seed of " << type << " decodes";
  EXPECT_GT(decodes, 0);
}

TEST(DecodeCountBound, ArmCommand) { check_every_count<arm_msgs::arm_command_t>("arm_command_t"); }
TEST(DecodeCountBound, ArmState) { check_every_count<arm_msgs::arm_state_t>("arm_state_t"); }
TEST(DecodeCountBound, Contact) { check_every_count<arm_msgs::contact_t>("contact_t"); }
TEST(DecodeCountBound, ControllerSelect) {
  check_every_count<arm_msgs::controller_select_t>("controller_select_t");
}
TEST(DecodeCountBound, ControllerStatus) {
  check_every_count<arm_msgs::controller_status_t>("controller_status_t");
}
TEST(DecodeCountBound, LyapunovReport) {
  check_every_count<arm_msgs::lyapunov_report_t>("lyapunov_report_t");
}
TEST(DecodeCountBound, ObjectiveTerm) {
  check_every_count<arm_msgs::objective_term_t>("objective_term_t");
}
TEST(DecodeCountBound, Obstacle) { check_every_count<arm_msgs::obstacle_t>("obstacle_t"); }
TEST(DecodeCountBound, ParameterEstimate) {
  check_every_count<arm_msgs::parameter_estimate_t>("parameter_estimate_t");
}
TEST(DecodeCountBound, PlanStatus) { check_every_count<arm_msgs::plan_status_t>("plan_status_t"); }
TEST(DecodeCountBound, PlannerRequest) {
  check_every_count<arm_msgs::planner_request_t>("planner_request_t");
}
TEST(DecodeCountBound, PlantPayload) {
  check_every_count<arm_msgs::plant_payload_t>("plant_payload_t");
}
TEST(DecodeCountBound, ArmDirectory) {
  check_every_count<arm_msgs::arm_directory_t>("arm_directory_t");
}
TEST(DecodeCountBound, Provenance) { check_every_count<arm_msgs::provenance_t>("provenance_t"); }
TEST(DecodeCountBound, ReferenceKnot) {
  check_every_count<arm_msgs::reference_knot_t>("reference_knot_t");
}
TEST(DecodeCountBound, ReferenceTrajectory) {
  check_every_count<arm_msgs::reference_trajectory_t>("reference_trajectory_t");
}
TEST(DecodeCountBound, Refusal) { check_every_count<arm_msgs::refusal_t>("refusal_t"); }
TEST(DecodeCountBound, SimControl) { check_every_count<arm_msgs::sim_control_t>("sim_control_t"); }
TEST(DecodeCountBound, StallEvent) { check_every_count<arm_msgs::stall_event_t>("stall_event_t"); }
TEST(DecodeCountBound, SupervisorEvent) {
  check_every_count<arm_msgs::supervisor_event_t>("supervisor_event_t");
}
TEST(DecodeCountBound, TaskObjective) {
  check_every_count<arm_msgs::task_objective_t>("task_objective_t");
}

}  // namespace
