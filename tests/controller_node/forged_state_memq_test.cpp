// Forged states with the plant's own session id and a seq far ahead (an unsigned arm_state_t
// anyone on the bus can send): they must not lock the controller out of its plant. The plant
// node (lockstep) and the controller node in one process over memq://, driven poll by poll;
// the test's Observer publishes the forged states from the plant's state handler. And a plant
// restarted with the same sender id (a new session_nonce), which is no forgery.
// Before LiveSequence, the first forged state made every genuine state "older than the newest":
// the controller stopped answering and the lockstep plant waited for good.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "memq_fixture.hpp"

namespace arm::controller {
namespace {

using namespace memq_testing;  // NOLINT(google-build-using-namespace): the fixture's vocabulary

constexpr double kDuration = 1.0;              // [s] sim time: 1000 states
constexpr std::int64_t kForgeAt = 300;         // genuine state seq after which the forger sends
constexpr std::int64_t kJump = 1'000'000'000;  // the forged seq is the genuine one plus this
// Waits of 5 ms the test allows in all while the plant waits for an answer: 2 s of wall time,
// 20 times the controller's state timeout (0.1 s), which bounds how long a taken forged jump
// can hold the controller off (LiveSequence rule 3).
constexpr int kMaxWaits = 400;

// Steps the lockstep plant until its run is done (true), it fails, or kMaxWaits waits pass;
// then delivers what is still queued.
bool run_lockstep(lcm::LCM& lcm, plant::PlantNode& plant) {
  EXPECT_TRUE(plant.begin_lockstep());
  bool done = false;
  int waits = 0;
  while (waits < kMaxWaits) {
    while (lcm.handleTimeout(0) > 0) {
    }
    const auto p = plant.poll_lockstep();
    if (p == plant::PlantNode::LockstepPoll::kDone) {
      done = true;
      break;
    }
    if (p == plant::PlantNode::LockstepPoll::kFailed) break;
    if (p == plant::PlantNode::LockstepPoll::kWaiting) {
      ++waits;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  while (lcm.handleTimeout(0) > 0) {
  }
  return done;
}

struct Outcome {
  bool done = false;
  std::int64_t plant_steps = 0;
  std::int64_t plant_refused = 0;
  ControllerNodeCounters counters;
  std::vector<refusal_t> refusals;
};

// Runs the lockstep loop; after genuine state kForgeAt the Observer publishes `forged` states
// with the plant's session and seqs kForgeAt + kJump, + kJump + 1, ...
Outcome run_with_forged_states(int forged) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNodeOptions po = plant_opts(kDuration);
  po.resend_interval = 0.01;  // [s] lockstep re-sends, so that a re-sync can happen
  plant::PlantNode plant(lcm, robot, rigid(), po);
  ControllerNode controller(lcm, robot, controller_opts());
  Observer obs(lcm);
  obs.script = [&](const arm_state_t& s) {
    if (s.seq != kForgeAt) return;
    for (int k = 0; k < forged; ++k) {
      arm_state_t f = s;  // the genuine state's content, a seq far ahead
      f.seq = s.seq + kJump + k;
      lcm.publish(std::string(kPrefix) + "/ARM_STATE", &f);
    }
  };
  Outcome out;
  out.done = run_lockstep(lcm, plant);
  out.plant_steps = plant.summary().steps;
  out.plant_refused = plant.summary().commands_refused;
  out.counters = controller.counters();
  out.refusals = obs.refusals;
  return out;
}

TEST(ForgedStateMemq, OneForgedStateFarAheadIsRefusedAndTheLoopRunsOn) {
  const Outcome o = run_with_forged_states(1);
  EXPECT_TRUE(o.done) << "the plant waited for an answer for good after step " << o.plant_steps;
  EXPECT_EQ(o.plant_steps, 1000);
  EXPECT_EQ(o.counters.state_jumps_refused, 1);
  EXPECT_EQ(o.counters.state_resyncs, 0);
  EXPECT_EQ(o.plant_refused, 0) << "the forged state was not answered";
  ASSERT_EQ(o.refusals.size(), 1u);
  EXPECT_EQ(o.refusals[0].reason_code, refusal_t::REASON_OUT_OF_RANGE);
  EXPECT_EQ(o.refusals[0].field, "seq");
  EXPECT_EQ(o.refusals[0].offending_seq, kForgeAt + kJump);
}

TEST(ForgedStateMemq, ForgedStatesThatConfirmTheirJumpHoldTheLoopOffOnlyUntilAResync) {
  const Outcome o = run_with_forged_states(3);
  EXPECT_TRUE(o.done) << "the plant waited for an answer for good after step " << o.plant_steps;
  EXPECT_EQ(o.plant_steps, 1000);
  EXPECT_EQ(o.counters.state_jumps_refused, 1) << "the first forged state";
  EXPECT_EQ(o.counters.state_resyncs, 1);
  // The two forged states taken were answered; the plant refused those answers (lockstep: they
  // answer no state it waits for).
  EXPECT_EQ(o.plant_refused, 2);
}

// The command-side twin: forged commands with the controller's session id and a seq far ahead
// (unsigned copies of its newest command, as anyone on the bus can send without --auth-key),
// answering state kForgeAt before the controller does. The Observer is constructed before the
// controller, so its state handler (which publishes the forgeries) runs first and the plant
// receives them ahead of the genuine answer. Before the gate's check 8 used LiveSequence, the
// first forged command was applied and every genuine command after it was "older": the
// lockstep plant waited for good.
struct CommandOutcome {
  bool done = false;
  std::int64_t plant_steps = 0;
  plant::PlantNodeSummary plant;
  std::vector<refusal_t> refusals;
};

CommandOutcome run_with_forged_commands(int forged) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNodeOptions po = plant_opts(kDuration);
  po.resend_interval = 0.01;  // [s] lockstep re-sends, so that a re-sync can happen
  plant::PlantNode plant(lcm, robot, rigid(), po);
  Observer obs(lcm);
  ControllerNode controller(lcm, robot, controller_opts());
  obs.script = [&](const arm_state_t& s) {
    if (s.seq != kForgeAt || obs.commands.empty()) return;
    for (int k = 0; k < forged; ++k) {
      arm_command_t f = obs.commands.back();  // the controller's answer to the state before
      f.seq += kJump + k;
      f.state_seq = s.seq;
      f.state_sender_id = s.sender_id;
      f.state_nonce = s.session_nonce;
      lcm.publish(std::string(kPrefix) + "/ARM_COMMAND", &f);
    }
  };
  CommandOutcome out;
  out.done = run_lockstep(lcm, plant);
  out.plant = plant.summary();
  out.plant_steps = out.plant.steps;
  for (const refusal_t& r : obs.refusals)
    if (r.channel == std::string(kPrefix) + "/ARM_COMMAND") out.refusals.push_back(r);
  return out;
}

TEST(ForgedCommandMemq, OneForgedCommandFarAheadIsRefusedAndTheLoopRunsOn) {
  const CommandOutcome o = run_with_forged_commands(1);
  EXPECT_TRUE(o.done) << "the plant waited for an answer for good after step " << o.plant_steps;
  EXPECT_EQ(o.plant_steps, 1000);
  EXPECT_EQ(o.plant.command_jumps_refused, 1);
  EXPECT_EQ(o.plant.command_resyncs, 0);
  EXPECT_EQ(o.plant.commands_refused, 1) << "only the forged command";
  ASSERT_EQ(o.refusals.size(), 1u);
  EXPECT_EQ(o.refusals[0].reason_code, refusal_t::REASON_OUT_OF_RANGE);
  EXPECT_EQ(o.refusals[0].field, "seq");
  EXPECT_EQ(o.refusals[0].offending_sender_id, kControllerSession);
}

TEST(ForgedCommandMemq, ForgedCommandsThatConfirmTheirJumpHoldTheLoopOffOnlyUntilAResync) {
  const CommandOutcome o = run_with_forged_commands(3);
  EXPECT_TRUE(o.done) << "the plant waited for an answer for good after step " << o.plant_steps;
  EXPECT_EQ(o.plant_steps, 1000);
  EXPECT_EQ(o.plant.command_jumps_refused, 1) << "the first forged command";
  EXPECT_EQ(o.plant.command_resyncs, 1);
  // The second forged command (the confirmation) answered state kForgeAt and was applied; the
  // third answered it again (refused: lockstep takes one answer per state), and so did the
  // genuine answer; then the genuine commands were older than the forged newest until it had
  // been silent for the watchdog timeout (0.1 s: about 10 lockstep re-sends of one state).
  EXPECT_GE(o.plant.commands_refused, 3);
}

// A plant restarted with the same fixed sender_id: its states carry a new session_nonce and
// count from seq 0 again. That is a new plant session (LiveSequence rule 1), followed at its
// first state, not a stream of "older" states refused until the old start has been silent for
// the state timeout. A scripted plant (states published by the test), lockstep; exact counts.
TEST(PlantRestartMemq, ARestartedPlantWithTheSameSenderIdIsFollowedFromItsFirstState) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  ControllerNode controller(lcm, robot, controller_opts());
  Observer obs(lcm);
  auto state = [&](std::int64_t seq, std::int64_t nonce) {
    arm_state_t s = two_link_state(seq, 0.1);
    s.session_nonce = nonce;
    s.arm_flags = arm_state_t::ARM_FLAG_LOCKSTEP;
    lcm.publish(std::string(kPrefix) + "/ARM_STATE", &s);
    while (lcm.handleTimeout(0) > 0) {
    }
  };
  constexpr std::int64_t kFirstStart = 0x1111, kSecondStart = 0x2222;
  for (std::int64_t k = 0; k < 50; ++k) state(k, kFirstStart);
  ASSERT_EQ(obs.commands.size(), 50u);
  EXPECT_EQ(obs.commands.back().state_nonce, kFirstStart);
  state(0, kSecondStart);  // the restart, at once (the first start's states are still live)
  ASSERT_EQ(obs.commands.size(), 51u) << "the restarted plant's first state was not answered";
  EXPECT_EQ(obs.commands.back().state_seq, 0);
  EXPECT_EQ(obs.commands.back().state_sender_id, kPlantSession);
  EXPECT_EQ(obs.commands.back().state_nonce, kSecondStart);
  EXPECT_TRUE(obs.refusals.empty()) << obs.refusals.front().reason;
  for (std::int64_t k = 1; k < 10; ++k) state(k, kSecondStart);
  EXPECT_EQ(obs.commands.size(), 60u);
  EXPECT_EQ(obs.commands.back().state_nonce, kSecondStart);
  EXPECT_EQ(controller.counters().state_resyncs, 0);
  EXPECT_EQ(controller.counters().state_jumps_refused, 0);
}

}  // namespace
}  // namespace arm::controller
