// Many arms on one bus, in one process (memq://): a fleet of 16 two-link arms
// (tests/launch/fleet_2link.yaml), arm i on the channel prefix planar_2link_<i> with its own
// plant, controller and planner nodes, all in lockstep in one thread (launch/sim/fleet.hpp).
//  - Each arm reaches its own set point.
//  - No cross-talk: the same fleet run twice, the second time with a new set point sent to arm 5
//    alone mid-run; arm 5 goes to it, and every other arm's states are bit-identical between the
//    two runs (its nodes never saw the message).
// The multi-process version of the same promise (separate processes over udpm:// in a network
// namespace) is tests/launch/launch_arms_netns_test.sh.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm/messages/decode.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "fleet.hpp"
#include "requests.hpp"

namespace arm::launch {
namespace {

namespace fs = std::filesystem;

constexpr int kArms = 16;
constexpr int kTarget = 5;                             // the arm the second run commands
constexpr double kCommandAt = 0.5;                     // [s] sim time of that command
const std::vector<double> kNewSetPoint = {-0.4, 1.0};  // [rad]

// Arm i's set point: spread over the workspace so that no two arms rest at the same posture.
std::vector<double> set_point_of(int i) { return {0.5 - 0.05 * i, 0.3 + 0.04 * i}; }

Scenario fleet_scenario() {
  const fs::path here = fs::path(ARM_SHARE_DIR).parent_path() / "tests" / "launch";
  return load_scenario((here / "fleet_2link.yaml").string(),
                       (fs::path(ARM_SHARE_DIR) / "robots").string());
}

// The states of one arm as its plant published them, and (optionally) a set point sent to that
// arm once its sim time reaches kCommandAt.
struct ArmRecord {
  lcm::LCM* lcm = nullptr;
  std::string prefix;
  std::vector<arm_msgs::arm_state_t> states;
  std::int64_t own_plant = 0;  // the sender id every state must carry
  int foreign = 0;             // states from another plant (cross-talk)
  bool command = false;
  bool commanded = false;
  requests::RequestStamper stamper{9999};  // the test's own client session
  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    auto m = messages::decode<arm_msgs::arm_state_t>(rbuf->data, static_cast<int>(rbuf->data_size));
    ASSERT_TRUE(m.has_value()) << prefix << ": a state that does not decode";
    if (m->sender_id != own_plant) ++foreign;
    if (command && !commanded && static_cast<double>(m->utime) * 1e-6 >= kCommandAt) {
      commanded = true;
      auto ref = requests::make_set_point(kNewSetPoint, *m);
      stamper.stamp(ref, prefix + "/ARM_REFERENCE", &*m);
      lcm->publish(prefix + "/ARM_REFERENCE", &ref);
    }
    states.push_back(*m);
  }
};

struct FleetRun {
  lcm::LCM lcm{"memq://"};
  std::unique_ptr<Fleet> fleet;
  std::vector<std::unique_ptr<ArmRecord>> records;
  int rc = -1;

  explicit FleetRun(bool command_target) {
    EXPECT_TRUE(lcm.good());
    std::vector<FleetArm> arms(kArms);
    for (int i = 0; i < kArms; ++i) arms[static_cast<std::size_t>(i)].set_point = set_point_of(i);
    FleetOptions opt;
    opt.base_sender_id = 7000;  // fixed sessions: the two runs must be comparable bit for bit
    fleet = std::make_unique<Fleet>(lcm, fleet_scenario(), arms, opt);
    for (int i = 0; i < kArms; ++i) {
      auto r = std::make_unique<ArmRecord>();
      r->lcm = &lcm;
      r->prefix = fleet->prefix(i);
      r->own_plant = fleet->plant(i).session();
      r->command = command_target && i == kTarget;
      lcm.subscribe(r->prefix + "/ARM_STATE", &ArmRecord::on_state, r.get());
      records.push_back(std::move(r));
    }
    rc = fleet->run();
  }
};

double error_norm(const arm_msgs::arm_state_t& s, const std::vector<double>& q_d) {
  double e2 = 0.0;
  for (std::size_t j = 0; j < q_d.size(); ++j) e2 += (s.q[j] - q_d[j]) * (s.q[j] - q_d[j]);
  return std::sqrt(e2);
}

bool bit_identical(const arm_msgs::arm_state_t& a, const arm_msgs::arm_state_t& b) {
  if (a.utime != b.utime || a.q.size() != b.q.size() || a.qd.size() != b.qd.size()) return false;
  return std::memcmp(a.q.data(), b.q.data(), a.q.size() * sizeof(double)) == 0 &&
         std::memcmp(a.qd.data(), b.qd.data(), a.qd.size() * sizeof(double)) == 0;
}

// Theorem 3: the error decays exponentially. Its slowest mode at these gains decays as about
// exp(-3.4 t) (measured on this fleet: 2.1e-3 rad at 2 s, 7.0e-5 rad at 3 s for arm 0), which
// leaves about 1e-7 rad after the 5 s run; 1e-6 rad is ten times that, and still 6e4 times
// smaller than the smallest distance between two arms' set points (0.064 rad), so an arm that
// went to another arm's set point, or stayed at its start, fails.
constexpr double kSetPointTolerance = 1e-6;  // [rad]

TEST(FleetMemq, SixteenArmsOnOneBusEachReachTheirOwnSetPoint) {
  FleetRun run(false);
  ASSERT_EQ(run.rc, 0);
  ASSERT_EQ(run.fleet->size(), kArms);
  for (int i = 0; i < kArms; ++i) {
    const ArmRecord& r = *run.records[static_cast<std::size_t>(i)];
    SCOPED_TRACE(r.prefix);
    ASSERT_GE(r.states.size(), 5000U) << "the plant publishes one state per 1 ms step for 5 s";
    EXPECT_EQ(r.foreign, 0) << "a state from another arm's plant on this arm's channel";
    EXPECT_LT(error_norm(r.states.back(), set_point_of(i)), kSetPointTolerance);
  }
  EXPECT_EQ(run.fleet->total_steps(), static_cast<std::int64_t>(kArms) * 5000);
}

TEST(FleetMemq, ASetPointSentToOneArmMovesThatArmAndNoOther) {
  FleetRun quiet(false);
  FleetRun commanded(true);
  ASSERT_EQ(quiet.rc, 0);
  ASSERT_EQ(commanded.rc, 0);
  const ArmRecord& target = *commanded.records[kTarget];
  ASSERT_TRUE(target.commanded);

  // 4.5 s after the command, from 0.9 rad away: the same decay leaves about 2e-7 rad.
  EXPECT_LT(error_norm(target.states.back(), kNewSetPoint), kSetPointTolerance)
      << "arm " << kTarget << " did not go to the set point sent to it";
  EXPECT_GT(error_norm(target.states.back(), set_point_of(kTarget)), 0.5);
  for (int i = 0; i < kArms; ++i) {
    if (i == kTarget) continue;
    SCOPED_TRACE(commanded.records[static_cast<std::size_t>(i)]->prefix);
    const auto& a = quiet.records[static_cast<std::size_t>(i)]->states;
    const auto& b = commanded.records[static_cast<std::size_t>(i)]->states;
    ASSERT_EQ(a.size(), b.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < a.size(); ++k) differ += bit_identical(a[k], b[k]) ? 0 : 1;
    EXPECT_EQ(differ, 0U) << "states that changed when another arm was commanded";
  }
}

TEST(FleetMemq, ArmValuesAreParsedAndBadOnesNamed) {
  const auto [i, q] = parse_arm_values("3:0.5,-1e-1", 16, 2);
  EXPECT_EQ(i, 3);
  EXPECT_EQ(q, (std::vector<double>{0.5, -0.1}));
  const auto message = [](const std::string& text) {
    try {
      (void)parse_arm_values(text, 4, 2);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("0.5,0.3").find("no arm index"), std::string::npos);
  EXPECT_NE(message("x:0.5,0.3").find("not an integer"), std::string::npos);
  EXPECT_NE(message("4:0.5,0.3").find("out of range"), std::string::npos);
  EXPECT_NE(message("1:0.5").find("1 values for a 2-joint arm"), std::string::npos);
  EXPECT_NE(message("1:0.5,nan").find("not a finite number"), std::string::npos);
  EXPECT_NE(message("1:0.5,").find("value 2 '' is not a finite number"), std::string::npos);
}

}  // namespace
}  // namespace arm::launch
