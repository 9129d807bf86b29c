// ControllerCore without a bus: decoded messages in, the messages it would publish out (in
// order) through a recording ControllerPublisher, its clocks injected. These are the node's
// decisions; controller_node_memq_test checks the same node on the bus with a plant.
// planar_2link at rest at q = 0 (pd_gravity holds it there), states made by the test.
#include "controller_core.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "arm/model/loaders.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "two_link_state.hpp"

namespace arm::controller {
namespace {

using arm_msgs::arm_state_t;
using arm_msgs::controller_select_t;
using arm_msgs::controller_status_t;
using arm_msgs::lyapunov_report_t;
using arm_msgs::refusal_t;

constexpr std::int64_t kPlant = 4242;  // the states' sender
constexpr std::int64_t kTool = 99;     // the test's own sender id (selections)
const std::string kStates = "arm1/ARM_STATE";

// Everything the core hands out, in order of kind.
struct Recorder final : ControllerPublisher {
  std::vector<arm_msgs::arm_command_t> commands;
  int commands_again = 0;
  std::vector<controller_status_t> statuses;
  std::vector<lyapunov_report_t> reports;
  std::vector<refusal_t> refusals;
  void command(const arm_msgs::arm_command_t& m) override { commands.push_back(m); }
  void command_again() override { ++commands_again; }
  void status(const controller_status_t& m) override { statuses.push_back(m); }
  void lyapunov(const lyapunov_report_t& m) override { reports.push_back(m); }
  void refusal(const refusal_t& m) override { refusals.push_back(m); }
  void stall(const arm_msgs::stall_event_t& /*m*/) override {}
  void estimate(const arm_msgs::parameter_estimate_t& /*m*/) override {}
};

model::RobotDescription two_link() {
  return model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
}

ControllerNodeOptions options() {
  ControllerNodeOptions o;
  o.prefix = "arm1";
  o.clock = ControllerClock::kLockstep;
  o.law = "pd_gravity";
  o.parameters = {{"kp", {20.0, 10.0}}, {"kd", {3.0, 0.5}}};
  o.sender_id = 5151;
  o.log = false;
  return o;
}

// A state of seq `seq` from kPlant (two_link_state.hpp).
arm_state_t state(std::int64_t seq, double value = 0.0) {
  return test::two_link_state_from(kPlant, seq, value);
}

controller_select_t selection(std::int64_t request, const std::string& law,
                              const ParameterValues& values, std::int64_t apply_at_utime) {
  controller_select_t m{};
  m.apply_at_utime = apply_at_utime;
  m.sender_id = kTool;
  m.seq = request;
  m.request_id = request;
  m.action = controller_select_t::ACTION_SELECT;
  m.law_name = law;
  for (const auto& [name, vs] : values) {
    for (double v : vs) {
      m.param_names.push_back(name);
      m.param_values.push_back(v);
    }
  }
  m.num_params = static_cast<std::int32_t>(m.param_names.size());
  return m;
}

TEST(ControllerCore, WithoutALawStatesAreAnsweredUnarmedAndTheStatusSaysWhy) {
  Recorder out;
  ControllerNodeOptions o = options();
  o.law.clear();
  o.parameters.clear();
  ControllerCore core(two_link(), o, out);
  for (int k = 0; k < 3; ++k) core.on_state(state(k), kStates, core.wall());
  ASSERT_EQ(out.commands.size(), 3u);
  for (const auto& c : out.commands) EXPECT_EQ(c.armed, 0);
  EXPECT_TRUE(out.reports.empty()) << "no report without a law";
  ASSERT_FALSE(out.statuses.empty());
  EXPECT_EQ(out.statuses.back().lifecycle_state, controller_status_t::STATE_INACTIVE);
  EXPECT_NE(out.statuses.back().note.find("no law selected"), std::string::npos);
  EXPECT_TRUE(std::isnan(out.statuses.back().v));
}

// One command per state, in order: the command answers the state it was computed from, and a
// re-send of that state (lockstep) gets the same command again without running the law.
TEST(ControllerCore, ARepeatedStateGetsTheCachedCommandWithoutRunningTheLaw) {
  Recorder out;
  ControllerCore core(two_link(), options(), out);
  core.on_state(state(0, 0.1), kStates, core.wall());
  core.on_state(state(0, 0.1), kStates, core.wall());
  ASSERT_EQ(out.commands.size(), 1u);
  EXPECT_EQ(out.commands_again, 1);
  EXPECT_EQ(out.commands[0].state_seq, 0);
  EXPECT_EQ(out.commands[0].state_sender_id, kPlant);
  EXPECT_EQ(out.commands[0].armed, 1);
  EXPECT_EQ(out.commands[0].law_name, "pd_gravity");
  EXPECT_EQ(core.counters().cycles, 1);
  EXPECT_EQ(core.counters().command_resends, 1);
  EXPECT_EQ(out.reports.size(), 1u);
}

TEST(ControllerCore, SaturationWithdrawsTheCertificateButNotTheCommand) {
  Recorder out;
  ControllerCore core(two_link(), options(), out);
  core.on_state(state(0, 0.1), kStates, core.wall());
  ASSERT_EQ(out.reports.size(), 1u);
  EXPECT_EQ(out.reports[0].status, lyapunov_report_t::CERT_CERTIFIED) << out.reports[0].reason;
  arm_state_t saturated = state(1, 0.1);
  saturated.joint_flags = {arm_state_t::JOINT_FLAG_TORQUE_SATURATED, 0};
  core.on_state(saturated, kStates, core.wall());
  ASSERT_EQ(out.reports.size(), 2u);
  EXPECT_EQ(out.reports[1].status, lyapunov_report_t::CERT_NO_CERTIFICATE);
  EXPECT_NE(out.reports[1].reason.find("joint 0 saturated"), std::string::npos)
      << out.reports[1].reason;
  EXPECT_EQ(out.commands.back().armed, 1) << "the law still commands; only the claim is withdrawn";
  core.on_state(state(3, 0.1), kStates, core.wall());  // state 2 was lost
  EXPECT_EQ(core.counters().states_missed, 1);
  EXPECT_EQ(out.reports.back().status, lyapunov_report_t::CERT_CERTIFIED);
}

TEST(ControllerCore, InvalidStatesAreRefusedNamingTheFieldNotAnswered) {
  Recorder out;
  ControllerCore core(two_link(), options(), out);
  arm_state_t three = state(0);
  three.num_joints = 3;
  core.on_state(three, kStates, core.wall());
  arm_state_t nan = state(0);
  nan.q[1] = std::nan("");
  core.on_state(nan, kStates, core.wall());
  EXPECT_TRUE(out.commands.empty());
  ASSERT_EQ(out.refusals.size(), 2u);
  EXPECT_EQ(out.refusals[0].reason_code, refusal_t::REASON_SIZE_MISMATCH);
  EXPECT_EQ(out.refusals[0].field, "num_joints");
  EXPECT_EQ(out.refusals[1].reason_code, refusal_t::REASON_NOT_FINITE);
  EXPECT_EQ(out.refusals[1].field, "q[1]");
  core.on_state(state(5), kStates, core.wall());
  core.on_state(state(4), kStates, core.wall());  // older than the newest
  ASSERT_EQ(out.refusals.size(), 3u);
  EXPECT_EQ(out.refusals[2].reason_code, refusal_t::REASON_STALE);
  EXPECT_EQ(out.commands.size(), 1u);
  EXPECT_EQ(core.counters().inputs_refused, 3);
}

// Realtime with an injected steady clock: no state for longer than --state-timeout makes the
// core stop commanding and say so (STATE_STALE); the next state brings the commands back. No
// sleep: the clock is the test's.
TEST(ControllerCore, StatesStoppingForTheTimeoutMakeTheStatusStale) {
  Recorder out;
  ControllerNodeOptions o = options();
  o.clock = ControllerClock::kRealtime;
  o.state_timeout = 0.05;  // [s]
  o.status_period = 10.0;  // only the statuses the timeout and the law change send
  double now = 100.0;      // [s] the test's steady clock
  ControllerCore core(two_link(), o, out, {[&now] { return now; }, [] { return 42; }});
  for (int k = 0; k < 5; ++k) {
    now += 1e-3;
    core.on_state(state(k), kStates, core.wall());
  }
  now += 0.04;  // within the timeout
  core.poll();
  EXPECT_FALSE(core.stale());
  now += 0.02;  // 60 ms since the last state
  core.poll();
  EXPECT_TRUE(core.stale());
  EXPECT_EQ(core.counters().state_timeouts, 1);
  const controller_status_t& st = out.statuses.back();
  EXPECT_EQ(st.lifecycle_state, controller_status_t::STATE_STALE);
  EXPECT_EQ(st.utime, 42) << "realtime statuses carry the wall clock";
  EXPECT_EQ(st.active_law, "pd_gravity") << "the law stays selected";
  EXPECT_TRUE(std::isnan(st.v)) << "no Lyapunov value is claimed while not commanding";
  EXPECT_EQ(out.commands.size(), 5u);
  core.on_state(state(5), kStates, core.wall());
  EXPECT_FALSE(core.stale());
  ASSERT_EQ(out.commands.size(), 6u);
  EXPECT_EQ(out.commands.back().armed, 1);
}

// A selection for a later state time is answered RESULT_SCHEDULED at once and applied at the
// first state at or after its time, whose command is the new law's.
TEST(ControllerCore, ATimedSelectionIsAnsweredScheduledThenAppliedAtItsStateTime) {
  Recorder out;
  ControllerNodeOptions o = options();
  o.max_torque_jump = 1e3;  // [N m] the swap's jump is not what this test checks
  ControllerCore core(two_link(), o, out);
  core.on_state(state(0), kStates, core.wall());
  core.on_select(selection(7, "computed_torque", {{"kp", {100.0}}, {"kd", {20.0}}}, 5000),
                 "arm1/CONTROLLER_SELECT");
  ASSERT_FALSE(out.statuses.empty());
  EXPECT_EQ(out.statuses.back().last_request_id, 7);
  EXPECT_EQ(out.statuses.back().last_request_result, controller_status_t::RESULT_SCHEDULED);
  EXPECT_EQ(out.statuses.back().num_scheduled, 1);
  for (int k = 1; k <= 6; ++k) core.on_state(state(k), kStates, core.wall());
  ASSERT_EQ(out.commands.size(), 7u);
  for (int k = 0; k <= 6; ++k) {
    EXPECT_EQ(out.commands[k].law_name, k < 5 ? "pd_gravity" : "computed_torque") << k;
  }
  EXPECT_EQ(out.statuses.back().last_request_result, controller_status_t::RESULT_ACCEPTED);
  EXPECT_EQ(out.statuses.back().num_scheduled, 0);
}

// Realtime: a scenario event is due by the state's sim time (scenario time), a request by its
// utime (wall time there). Exact: the set point is copied into the report, not computed.
TEST(ControllerCore, RealtimeScenarioEventsAreDueBySimTimeAndRequestsByStateTime) {
  Recorder out;
  ControllerNodeOptions o = options();
  o.clock = ControllerClock::kRealtime;
  o.state_timeout = 100.0;
  o.status_period = 100.0;
  o.max_torque_jump = 1e3;  // [N m] the swap's jump is not what this test checks
  o.set_point = {0.25, -0.5};
  ScheduledEvent goal;
  goal.kind = ScheduledEvent::Kind::kSetPoint;
  goal.at = 0.005;  // [s] sim time: the state of seq 5
  goal.set_point = {0.5, 0.25};
  o.schedule = {goal};
  double now = 0.0;
  ControllerCore core(two_link(), o, out, {[&now] { return now; }, [] { return 0; }});
  constexpr std::int64_t kWall = 1'798'135'700'000'000;  // [us] a wall-clock utime
  auto send = [&](std::int64_t seq) {
    arm_state_t s = state(seq);
    s.utime = kWall + 1000 * seq;  // sim_utime stays 1 ms x seq
    now += 1e-3;
    core.on_state(s, kStates, core.wall());
  };
  send(0);
  core.on_select(selection(3, "computed_torque", {{"kp", {100.0}}, {"kd", {20.0}}}, kWall + 8000),
                 "arm1/CONTROLLER_SELECT");
  for (std::int64_t k = 1; k < 12; ++k) send(k);
  ASSERT_EQ(out.reports.size(), 12u);
  for (std::size_t k = 0; k < 12; ++k) {
    EXPECT_EQ(out.reports[k].q_desired[0], k < 5 ? 0.25 : 0.5) << "state " << k;
    EXPECT_EQ(out.commands[k].law_name, k < 8 ? "pd_gravity" : "computed_torque") << k;
  }
}

TEST(ControllerCore, LyapunovReportsCanBeThinnedOut) {
  Recorder out;
  ControllerNodeOptions o = options();
  o.lyapunov_every = 10;
  ControllerCore core(two_link(), o, out);
  for (int k = 0; k <= 30; ++k) core.on_state(state(k, 0.1), kStates, core.wall());
  ASSERT_EQ(out.reports.size(), 4u);  // states 0, 10, 20, 30
  for (std::size_t i = 0; i < out.reports.size(); ++i)
    EXPECT_EQ(out.reports[i].state_seq, static_cast<std::int64_t>(10 * i));
  o.lyapunov_every = 0;
  EXPECT_THROW(ControllerCore(two_link(), o, out), std::invalid_argument);
}

}  // namespace
}  // namespace arm::controller
