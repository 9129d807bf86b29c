// Authenticated commands and selections, plant and controller nodes in one
// process over memq:// in lockstep, both with the same key. A rogue publisher on the same bus
// sends unsigned, wrongly keyed and altered commands and selections; every one is refused with
// REASON_UNAUTHENTICATED and counted, none is applied, and the signed closed loop runs as
// without authentication. A replayed signed selection (same seq) is refused as stale. Counts are
// exact: memq loses nothing.
#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include "arm/messages/message_auth.hpp"
#include "controller_node.hpp"
#include "memq_fixture.hpp"
#include "plant_node.hpp"

namespace arm::controller {
namespace {

using namespace memq_testing;  // NOLINT(google-build-using-namespace): the fixture's vocabulary

constexpr std::int64_t kRogue = 666;
constexpr double kDuration = 1.0;  // [s] sim time
const Eigen::Vector2d kGoal(0.6, -0.3);

messages::AuthKey key(std::uint8_t fill) {
  messages::AuthKey k;
  k.bytes.fill(fill);
  return k;
}

arm_command_t rogue_command(const arm_state_t& s, std::int64_t seq) {
  arm_command_t c{};
  c.utime = s.utime;
  c.sender_id = kRogue;
  c.seq = seq;
  c.state_seq = s.seq;
  c.state_sender_id = s.sender_id;
  c.state_nonce = s.session_nonce;
  c.armed = 1;
  c.mode = arm_command_t::MODE_TORQUE;
  c.controller_name = "rogue";
  c.law_name = "rogue";
  c.num_joints = 2;
  c.value = {50.0, -50.0};  // would throw the arm about if applied
  return c;
}

controller_select_t selection(std::int64_t seq, const std::string& law) {
  controller_select_t m{};
  m.sender_id = kTool;
  m.seq = seq;
  m.request_id = seq + 1;
  m.action = controller_select_t::ACTION_SELECT;
  m.law_name = law;
  m.num_params = 0;
  return m;
}

TEST(Authentication, SignedLoopRunsWhileUnsignedForgedAndAlteredMessagesAreRefusedAndCounted) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  const messages::AuthKey k = key(0x5a);
  plant::PlantNodeOptions po = plant_opts(kDuration);
  po.auth_key = k;
  ControllerNodeOptions co = controller_opts();
  co.auth_key = k;
  plant::PlantNode plant(lcm, robot, rigid(), po);
  ControllerNode controller(lcm, robot, co);
  Observer obs(lcm);
  obs.set_point(kGoal);
  const std::string ch_command = std::string(kPrefix) + "/ARM_COMMAND";
  const std::string ch_select = std::string(kPrefix) + "/CONTROLLER_SELECT";
  std::int64_t rogue_seq = 0, rogue_commands = 0, rogue_selects = 0;
  obs.script = [&](const arm_state_t& s) {
    if (s.seq % 50 != 10) return;
    // Before the controller's answer to this state (memq delivers in publish order):
    arm_command_t unsigned_cmd = rogue_command(s, ++rogue_seq);  // 1: unsigned
    lcm.publish(ch_command, &unsigned_cmd);
    arm_command_t other_key = rogue_command(s, ++rogue_seq);  // 2: another key
    messages::sign(other_key, key(0x5b), ch_command);
    lcm.publish(ch_command, &other_key);
    arm_command_t altered = rogue_command(s, ++rogue_seq);  // 3: signed, then changed
    messages::sign(altered, k, ch_command);
    altered.value[0] = 40.0;
    lcm.publish(ch_command, &altered);
    arm_command_t elsewhere = rogue_command(s, ++rogue_seq);  // 4: signed for another arm
    messages::sign(elsewhere, k, "arm2/ARM_COMMAND");
    lcm.publish(ch_command, &elsewhere);
    rogue_commands += 4;
    controller_select_t sel = selection(1000 + s.seq, "computed_torque");  // unsigned
    lcm.publish(ch_select, &sel);
    ++rogue_selects;
  };
  ASSERT_EQ(plant.run(), 0);
  obs.script = nullptr;
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_GT(rogue_commands, 0);

  // Every state answered by the controller, none by the rogue; the signed loop converged.
  const auto n_states = static_cast<std::size_t>(std::llround(kDuration / 1e-3)) + 1;
  ASSERT_EQ(obs.states.size(), n_states);
  for (std::size_t k2 = 1; k2 < obs.states.size(); ++k2) {
    ASSERT_EQ(obs.states[k2].last_command_sender_id, kControllerSession) << "state " << k2;
  }
  const plant::PlantNodeSummary ps = plant.summary();
  EXPECT_EQ(ps.commands_unauthenticated, rogue_commands);
  EXPECT_EQ(ps.commands_refused, rogue_commands);
  // one answer per state (the plant takes the answer to its last state before it stops)
  EXPECT_EQ(ps.commands_applied, static_cast<std::int64_t>(n_states));
  EXPECT_EQ(controller.counters().selects_unauthenticated, rogue_selects);
  EXPECT_EQ(controller.law_switch().active_name(), "pd_gravity") << "no rogue selection applied";
  std::int64_t refused_auth = 0;
  for (const auto& r : obs.refusals) {
    EXPECT_EQ(r.reason_code, refusal_t::REASON_UNAUTHENTICATED) << r.reason;
    if (r.reason_code == refusal_t::REASON_UNAUTHENTICATED) ++refused_auth;
  }
  EXPECT_EQ(refused_auth, rogue_commands + rogue_selects);
  // Every command the controller sent carries a tag that verifies.
  ASSERT_FALSE(obs.commands.empty());
  for (const auto& c : obs.commands) {
    if (c.sender_id != kControllerSession) continue;
    ASSERT_EQ(messages::verify(c, k, ch_command), messages::AuthResult::kOk);
  }
  // pd_gravity from 0 towards kGoal over 1 s at decay rates ~4/s and ~14/s: well under 0.1 rad
  // (a rogue torque of 50 N m applied even once would leave the arm far off).
  const auto& last = obs.states.back();
  EXPECT_LT(std::hypot(last.q[0] - kGoal[0], last.q[1] - kGoal[1]), 0.1);
}

TEST(Authentication, ASignedSelectionIsAppliedOnceAndItsReplayIsRefusedAsStale) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  const messages::AuthKey k = key(0x11);
  plant::PlantNodeOptions po = plant_opts(0.3);
  po.auth_key = k;
  ControllerNodeOptions co = controller_opts();
  co.auth_key = k;
  plant::PlantNode plant(lcm, robot, rigid(), po);
  ControllerNode controller(lcm, robot, co);
  Observer obs(lcm);
  obs.set_point(kGoal);
  const std::string ch_select = std::string(kPrefix) + "/CONTROLLER_SELECT";
  controller_select_t signed_sel = selection(7, "computed_torque");
  signed_sel.num_params = 2;
  signed_sel.param_names = {"kp", "kd"};
  signed_sel.param_values = {100.0, 20.0};
  messages::sign(signed_sel, k, ch_select);
  obs.script = [&](const arm_state_t& s) {
    if (s.seq == 100) lcm.publish(ch_select, &signed_sel);
    if (s.seq == 200) lcm.publish(ch_select, &signed_sel);  // the same bytes again: a replay
  };
  ASSERT_EQ(plant.run(), 0);
  obs.script = nullptr;
  while (lcm.handleTimeout(0) > 0) {
  }
  EXPECT_EQ(controller.law_switch().num_swaps(), 2);  // the initial law, and the one swap
  EXPECT_EQ(controller.law_switch().active_name(), "computed_torque");
  EXPECT_EQ(controller.counters().selects_replayed, 1);
  ASSERT_EQ(obs.refusals.size(), 1u);
  EXPECT_EQ(obs.refusals[0].reason_code, refusal_t::REASON_STALE);
  EXPECT_EQ(obs.refusals[0].field, "seq");
}

}  // namespace
}  // namespace arm::controller
