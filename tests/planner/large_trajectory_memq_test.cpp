// The planner's --knot-interval makes an executed OMPL plan for the
// 7-DOF Panda a trajectory of more than 20,000 knots (~5 MB here, 77 LCM datagrams), which survives
// encode/decode byte for byte and which the controller's trajectory input accepts (its status
// names the version; no refusal). The plant, controller and planner nodes share one memq:// LCM
// in lockstep, so nothing is lost: what is checked is size and acceptance, not the network
// (tests/safety/large_trajectory_resend_under_datagram_loss_test.sh does that).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "memq_fixture.hpp"
#include "planner_node.hpp"

namespace arm::planner {
namespace {

using arm_msgs::plan_status_t;
using arm_msgs::planner_request_t;
using arm_msgs::reference_trajectory_t;
using namespace controller::memq_testing;  // NOLINT(google-build-using-namespace): the fixture

// The launch files' ready pose of the Panda (launch/scenarios/computed_torque_panda.yaml).
const std::vector<double> kReady = {0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785};
const std::vector<double> kGoal = {0.6, -0.3, 0.4, -1.8, 0.3, 1.9, 1.2};
constexpr int kKnots = 20000;

struct References {
  std::vector<std::vector<std::uint8_t>> bytes;  // every ARM_REFERENCE as published
  void on(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    const auto* b = static_cast<const std::uint8_t*>(rbuf->data);
    bytes.emplace_back(b, b + rbuf->data_size);
  }
};

struct Plans {
  std::vector<plan_status_t> all;
  void on(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    if (auto s = decode<plan_status_t>(rbuf)) all.push_back(*s);
  }
};

TEST(LargeTrajectory, TwentyThousandKnotPandaPlanRoundTripsAndTheControllerAcceptsIt) {
  lcm::LCM lcm("memq://");
  const auto robot = model::load_robot("panda", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
  plant::PlantNodeOptions po = plant_opts(1.0);
  po.initial_q = kReady;
  plant::PlantNode plant(lcm, robot, rigid(), po);
  controller::ControllerNodeOptions co;
  co.prefix = kPrefix;
  co.clock = controller::ControllerClock::kLockstep;
  co.law = "computed_torque";
  co.parameters = {{"kp", {100.0}}, {"kd", {20.0}}};
  co.sender_id = kControllerSession;
  co.log = false;
  controller::ControllerNode ctrl(lcm, robot, co);
  PlannerNodeOptions pl;
  pl.prefix = kPrefix;
  pl.sender_id = 777;
  pl.tracking_gains = {{"kp", {100.0}}, {"kd", {20.0}}};
  pl.log = false;
  pl.resend_period = 0.25;  // [s] of state time: the publication and ~3 re-sends in the run
  // The plan lasts ~2 s (the joint with the largest move, 0.6 rad at 5 rad/s^2 and 2.6 rad/s,
  // a triangle of 2 sqrt(0.6 / 5) = 0.69 s; OMPL may add corners): 1/20000 of the shortest
  // plausible duration, 0.5 s, gives at least 20,000 knots.
  pl.knot_interval = 0.5 / kKnots;
  PlannerNode planner(lcm, robot, pl);
  Observer obs(lcm);
  References refs;
  Plans plans;
  lcm.subscribe(std::string(kPrefix) + "/ARM_REFERENCE", &References::on, &refs);
  lcm.subscribe(std::string(kPrefix) + "/PLAN_STATUS", &Plans::on, &plans);
  obs.script = [&](const arm_state_t& s) {
    if (s.seq != 50) return;
    planner_request_t m{};
    m.sender_id = kTool;
    m.seq = 1;
    m.request_id = 1;
    m.method = "RRTConnect";
    m.execute = true;
    m.goal_kind = planner_request_t::GOAL_JOINT;
    m.num_joints = static_cast<std::int32_t>(kGoal.size());
    m.q_goal = kGoal;
    m.goal_quaternion[0] = 1.0;
    m.time_limit = 5.0;
    lcm.publish(std::string(kPrefix) + "/PLANNER_REQUEST", &m);
  };
  ASSERT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(plans.all.size(), 1U);
  ASSERT_EQ(plans.all[0].result, plan_status_t::RESULT_SUCCESS) << plans.all[0].reason;
  ASSERT_GE(refs.bytes.size(), 2U) << "the publication and its re-sends";
  const std::vector<std::uint8_t>& wire = refs.bytes[0];
  for (const auto& copy : refs.bytes) EXPECT_EQ(copy, wire) << "a re-send is the same bytes";
  // Decode, and encode again: the same bytes.
  reference_trajectory_t t;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(t.decode(wire.data(), 0, static_cast<int>(wire.size())), static_cast<int>(wire.size()));
  const double decode_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<std::uint8_t> again(static_cast<std::size_t>(t.getEncodedSize()));
  ASSERT_EQ(t.encode(again.data(), 0, static_cast<int>(again.size())),
            static_cast<int>(again.size()));
  EXPECT_EQ(again, wire) << "encode(decode(bytes)) differs from the bytes";
  EXPECT_GE(t.num_knots, kKnots);
  // 180 bytes a knot (t, num_joints, 3 x 7 doubles) and a small header: several megabytes,
  // far more than one UDP datagram (64 KB).
  EXPECT_GE(wire.size(), static_cast<std::size_t>(kKnots) * 180U);
  for (int k = 1; k < t.num_knots; ++k) {
    ASSERT_GT(t.knots[static_cast<std::size_t>(k)].t, t.knots[static_cast<std::size_t>(k - 1)].t);
    ASSERT_LE(t.knots[static_cast<std::size_t>(k)].t - t.knots[static_cast<std::size_t>(k - 1)].t,
              pl.knot_interval + 1e-12);
  }
  // Accepted: the controller's status names this trajectory and version, and nothing refused
  // (the re-sends are ignored: same sender, id and version).
  EXPECT_TRUE(obs.refusals.empty()) << obs.refusals.front().reason;
  ASSERT_FALSE(obs.statuses.empty());
  EXPECT_EQ(obs.statuses.back().active_trajectory_id, t.trajectory_id);
  EXPECT_EQ(obs.statuses.back().active_trajectory_version, t.version);
  EXPECT_EQ(obs.statuses.back().active_law, "computed_torque");
  std::printf("ARM_REFERENCE: %d knots, %zu bytes, %zu copies, decode %.1f ms\n", t.num_knots,
              wire.size(), refs.bytes.size(), decode_s * 1e3);
}

}  // namespace
}  // namespace arm::planner
