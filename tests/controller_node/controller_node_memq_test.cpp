// The plant node (lockstep) and the controller node in one process over memq://, on one
// lcm::LCM: PlantNode::run() dispatches every handler, the controller's included, so both nodes
// run in this thread with no timing in the loop. planar_2link with motors, friction, saturation
// and hard stops off (the rigid arm of eq. 15, as in the controller library's tests).
// Wall clock (label wallclock): one case runs the controller in realtime, the state timeout; its
// test sleeps past the timeout (80 ms against 50 ms), which scheduling can only lengthen.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "memq_fixture.hpp"

namespace arm::controller {
namespace {

using namespace memq_testing;  // NOLINT(google-build-using-namespace): the fixture's vocabulary

const Eigen::Vector2d kGoal(1.0, -0.5);  // [rad]
constexpr std::int64_t kSwapAt = 2000;   // state seq at which the swap is requested
constexpr std::int64_t kBadAt = 2500;    // ... and the bad selection
constexpr double kDuration = 3.0;        // [s] sim time

struct RunResult {
  std::vector<std::vector<std::uint8_t>> state_bytes;
  std::vector<arm_state_t> states;
  std::vector<arm_command_t> commands;
  std::vector<controller_status_t> statuses;
  std::vector<lyapunov_report_t> reports;
  std::vector<refusal_t> refusals;
  ControllerNodeCounters counters;
  std::int64_t swaps = 0, refusals_counted = 0;
  plant::PlantNodeSummary plant_summary;
};

RunResult closed_loop_run() {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(kDuration));
  ControllerNode controller(lcm, robot, controller_opts());
  Observer obs(lcm);
  obs.set_point(kGoal);  // queued before the plant's first state
  obs.script = [&](const arm_state_t& s) {
    if (s.seq == 100) obs.malformed_selects();
    if (s.seq == kSwapAt) obs.select(1, "computed_torque", {{"kp", {100.0}}, {"kd", {20.0}}});
    if (s.seq == kBadAt) obs.select(2, "no_such_law");
  };
  EXPECT_EQ(plant.run(), 0);
  obs.script = nullptr;
  while (lcm.handleTimeout(0) > 0) {
  }
  RunResult r;
  r.state_bytes = obs.state_bytes;
  r.states = obs.states;
  r.commands = obs.commands;
  r.statuses = obs.statuses;
  r.reports = obs.reports;
  r.refusals = obs.refusals;
  r.counters = controller.counters();
  r.swaps = controller.law_switch().num_swaps();
  r.refusals_counted = controller.law_switch().num_refusals();
  r.plant_summary = plant.summary();
  return r;
}

double error_at(const arm_state_t& s) {
  return std::max(std::abs(s.q[0] - kGoal[0]), std::abs(s.q[1] - kGoal[1]));
}

TEST(ControllerNodeMemq, ConvergesSwapsRefusesAndRepeatsBitForBit) {
  const RunResult a = closed_loop_run();
  const auto n_states = static_cast<std::size_t>(std::llround(kDuration / 1e-3)) + 1;
  ASSERT_EQ(a.states.size(), n_states);

  // Every state answered exactly once, in order, armed, torque mode, naming the state.
  EXPECT_EQ(a.plant_summary.state_resends, 0);
  EXPECT_EQ(a.plant_summary.commands_refused, 0);
  ASSERT_EQ(a.commands.size(), n_states);  // the last state is answered after run() returned
  for (std::size_t k = 0; k < a.commands.size(); ++k) {
    const arm_command_t& c = a.commands[k];
    ASSERT_EQ(c.state_seq, static_cast<std::int64_t>(k));
    ASSERT_EQ(c.state_sender_id, kPlantSession);
    ASSERT_EQ(c.sender_id, kControllerSession);
    ASSERT_EQ(c.seq, static_cast<std::int64_t>(k));
    ASSERT_EQ(c.armed, 1);
    ASSERT_EQ(c.mode, arm_command_t::MODE_TORQUE);
    ASSERT_EQ(c.utime, a.states[k].utime);
    ASSERT_EQ(c.law_name,
              static_cast<std::int64_t>(k) <= kSwapAt ? "pd_gravity" : "computed_torque")
        << "command " << k;
  }

  // pd_gravity converges (Theorem 3): 2 s at decay rates of ~4/s and ~14/s.
  const double e_swap = error_at(a.states[static_cast<std::size_t>(kSwapAt)]);
  std::cout << "error at the swap (t = 2 s, pd_gravity): " << e_swap
            << " rad; at the end (computed_torque): " << error_at(a.states.back()) << " rad\n";
  EXPECT_LT(e_swap, 1e-3);
  EXPECT_LT(error_at(a.states.back()), 1e-3);
  EXPECT_GT(std::abs(a.states[500].q[0]), 0.1) << "the arm moved";

  // The nominal run never contradicts its certificate.
  for (const auto& r : a.reports) {
    ASSERT_NE(r.status, lyapunov_report_t::CERT_VIOLATED) << r.reason;
  }
  EXPECT_EQ(a.counters.lyapunov_violations, 0);

  // The newest status carries the active law's V (computed torque's is finite and >= 0).
  ASSERT_FALSE(a.statuses.empty());
  EXPECT_EQ(a.statuses.back().active_law, "computed_torque");
  EXPECT_TRUE(std::isfinite(a.statuses.back().v) && a.statuses.back().v >= 0.0)
      << a.statuses.back().v;
  EXPECT_TRUE(a.statuses.back().note.empty()) << a.statuses.back().note;

  // The swap: a status reports it, with the request answered.
  bool saw_swap = false, saw_refusal = false;
  for (const auto& st : a.statuses) {
    if (st.last_request_id == 1 && st.active_law == "computed_torque" && st.num_swaps == 2 &&
        st.lifecycle_state == controller_status_t::STATE_ACTIVE) {
      saw_swap = true;
      EXPECT_EQ(st.last_request_result, controller_status_t::RESULT_ACCEPTED);
      EXPECT_EQ(st.last_request_sender_id, kTool);
      // computed_torque's parameters, expanded per joint
      ASSERT_EQ(st.num_params, static_cast<std::int32_t>(st.param_names.size()));
      EXPECT_NE(std::find(st.param_names.begin(), st.param_names.end(), "kp[1]"),
                st.param_names.end());
    }
    if (st.last_request_id == 2) {
      saw_refusal = true;
      EXPECT_EQ(st.last_request_result, controller_status_t::RESULT_REFUSED);
      EXPECT_EQ(st.active_law, "computed_torque");
      EXPECT_EQ(st.num_refused, 1);
      EXPECT_NE(st.last_refusal_reason.find("unknown law 'no_such_law'"), std::string::npos)
          << st.last_refusal_reason;
    }
  }
  EXPECT_TRUE(saw_swap);
  EXPECT_TRUE(saw_refusal);
  EXPECT_EQ(a.swaps, 2);  // the initial law, then computed_torque
  EXPECT_EQ(a.refusals_counted, 1);
  // A status at a fixed rate (every 0.1 s of sim time) besides the answers.
  EXPECT_GE(a.statuses.size(), 30u);

  // The malformed selects were refused and counted, the node went on.
  EXPECT_EQ(a.counters.inputs_refused, 2);
  ASSERT_EQ(a.refusals.size(), 2u);
  for (const auto& r : a.refusals) {
    EXPECT_EQ(r.reason_code, refusal_t::REASON_DECODE_FAILED);
    EXPECT_EQ(r.node_name, "arm-controller");
  }

  // One Lyapunov report per cycle; certified for pd_gravity with the exact model at a set point.
  ASSERT_EQ(a.reports.size(), n_states);
  EXPECT_EQ(a.reports[10].law_name, "pd_gravity");
  EXPECT_EQ(a.reports[10].status, lyapunov_report_t::CERT_CERTIFIED) << a.reports[10].reason;
  EXPECT_TRUE(std::isnan(a.reports[0].vdot_measured));
  EXPECT_TRUE(std::isfinite(a.reports[10].vdot_measured));
  EXPECT_TRUE(std::isnan(a.reports[static_cast<std::size_t>(kSwapAt) + 1].vdot_measured))
      << "V is not differenced across a swap";
  EXPECT_LT(a.reports[static_cast<std::size_t>(kSwapAt)].v, a.reports[10].v);

  // Two identical runs: identical bytes, the final state included.
  const RunResult b = closed_loop_run();
  ASSERT_EQ(a.state_bytes.size(), b.state_bytes.size());
  for (std::size_t k = 0; k < a.state_bytes.size(); ++k)
    ASSERT_EQ(a.state_bytes[k], b.state_bytes[k]) << "state " << k;
  EXPECT_EQ(a.states.back().q, b.states.back().q);
}

TEST(ControllerNodeMemq, WithoutALawStatesAreAnsweredUnarmed) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(0.05));
  ControllerNodeOptions o = controller_opts();
  o.law.clear();
  o.parameters.clear();
  ControllerNode controller(lcm, robot, o);
  Observer obs(lcm);
  EXPECT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(obs.commands.size(), 51u);
  for (const auto& c : obs.commands) EXPECT_EQ(c.armed, 0);
  EXPECT_EQ(plant.summary().commands_refused, 0);
  EXPECT_TRUE(obs.reports.empty());
  ASSERT_FALSE(obs.statuses.empty());
  EXPECT_EQ(obs.statuses.back().lifecycle_state, controller_status_t::STATE_INACTIVE);
  EXPECT_NE(obs.statuses.back().note.find("no law selected"), std::string::npos);
  EXPECT_TRUE(std::isnan(obs.statuses.back().v));
}

TEST(ControllerNodeMemq, BadOptionsAndABadInitialLawAreErrors) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  ControllerNodeOptions o = controller_opts();
  o.law = "no_such_law";
  EXPECT_THROW(ControllerNode(lcm, robot, o), std::invalid_argument);
  o = controller_opts();
  o.parameters = {{"kp", {-1.0}}};
  EXPECT_THROW(ControllerNode(lcm, robot, o), std::invalid_argument);
  o = controller_opts();
  o.state_timeout = 0.0;
  EXPECT_THROW(ControllerNode(lcm, robot, o), std::invalid_argument);
  o = controller_opts();
  o.prefix = "/bad";
  EXPECT_THROW(ControllerNode(lcm, robot, o), std::invalid_argument);
}

// Realtime: states from a scripted plant on the bus; when they stop for --state-timeout the node
// stops commanding and says so in its status; when they resume it commands again.
TEST(ControllerNodeMemq, RealtimeStateTimeoutStopsCommandingAndSaysSo) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  ControllerNodeOptions o = controller_opts();
  o.clock = ControllerClock::kRealtime;
  o.state_timeout = 0.05;  // [s]
  o.status_period = 10.0;  // only the statuses the timeout and the law change send
  ControllerNode controller(lcm, robot, o);
  Observer obs(lcm);
  std::int64_t seq = 0;
  auto send_state = [&] {
    const arm_state_t s = two_link_state(seq++);
    lcm.publish(std::string(kPrefix) + "/ARM_STATE", &s);
    while (lcm.handleTimeout(0) > 0) {
    }
  };
  for (int k = 0; k < 5; ++k) send_state();
  ASSERT_EQ(obs.commands.size(), 5u);
  EXPECT_EQ(obs.commands.back().armed, 1);
  EXPECT_FALSE(controller.stale());
  controller.poll();  // within the timeout: nothing
  EXPECT_FALSE(controller.stale());

  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  controller.poll();
  while (lcm.handleTimeout(0) > 0) {
  }
  EXPECT_TRUE(controller.stale());
  EXPECT_EQ(controller.counters().state_timeouts, 1);
  ASSERT_FALSE(obs.statuses.empty());
  const controller_status_t& st = obs.statuses.back();
  EXPECT_EQ(st.lifecycle_state, controller_status_t::STATE_STALE);
  EXPECT_EQ(st.active_law, "pd_gravity") << "the law stays selected";
  EXPECT_NE(st.note.find("no state for"), std::string::npos) << st.note;
  EXPECT_TRUE(std::isnan(st.v)) << "no Lyapunov value is claimed while not commanding";
  EXPECT_EQ(obs.commands.size(), 5u) << "no command without a state";

  send_state();  // states resume
  EXPECT_FALSE(controller.stale());
  ASSERT_EQ(obs.commands.size(), 6u);
  EXPECT_EQ(obs.commands.back().armed, 1);
  EXPECT_EQ(obs.commands.back().state_seq, 5);
}

TEST(ControllerNodeMemq, MalformedAndInvalidStatesAreRefusedNotAnswered) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  ControllerNode controller(lcm, robot, controller_opts());
  Observer obs(lcm);
  const std::string ch = std::string(kPrefix) + "/ARM_STATE";
  arm_state_t s{};
  s.sender_id = kPlantSession;
  s.num_joints = 3;  // the 2-link has 2
  s.joint_names = {"a", "b", "c"};
  for (auto* v : {&s.q, &s.qd, &s.motor_q, &s.motor_qd, &s.tau_measured, &s.tau_applied,
                  &s.voltage_applied, &s.motor_current})
    v->assign(3, 0.0);
  s.joint_flags.assign(3, 0);
  lcm.publish(ch, &s);
  std::vector<std::uint8_t> b(static_cast<std::size_t>(s.getEncodedSize()));
  s.encode(b.data(), 0, static_cast<int>(b.size()));
  b.resize(60);  // truncated, num_joints claims 3 joints
  lcm.publish(ch, b.data(), static_cast<unsigned int>(b.size()));
  while (lcm.handleTimeout(0) > 0) {
  }
  EXPECT_TRUE(obs.commands.empty());
  EXPECT_EQ(controller.counters().inputs_refused, 2);
  ASSERT_EQ(obs.refusals.size(), 2u);
  EXPECT_EQ(obs.refusals[0].reason_code, refusal_t::REASON_SIZE_MISMATCH);
  EXPECT_EQ(obs.refusals[1].reason_code, refusal_t::REASON_DECODE_FAILED);
}

// A scripted plant: a lockstep re-send of state k gets the cached command (same bytes, the law
// not evaluated again); a state whose joint flags show saturation withdraws the certificate.
TEST(ControllerNodeMemq, ResendGetsTheCachedCommandAndSaturationWithdrawsTheCertificate) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  ControllerNode controller(lcm, robot, controller_opts());
  Observer obs(lcm);
  auto state = [&](std::int64_t seq, std::int32_t flags0) {
    arm_state_t s = two_link_state(seq, 0.1);
    s.arm_flags = arm_state_t::ARM_FLAG_LOCKSTEP;
    s.joint_flags = {flags0, 0};
    lcm.publish(std::string(kPrefix) + "/ARM_STATE", &s);
    while (lcm.handleTimeout(0) > 0) {
    }
  };
  state(0, 0);
  state(0, 0);  // re-send
  ASSERT_EQ(obs.command_bytes.size(), 2u);
  EXPECT_EQ(obs.command_bytes[0], obs.command_bytes[1]);
  EXPECT_EQ(controller.counters().cycles, 1);
  EXPECT_EQ(controller.counters().command_resends, 1);
  ASSERT_EQ(obs.reports.size(), 1u);
  EXPECT_EQ(obs.reports[0].status, lyapunov_report_t::CERT_CERTIFIED) << obs.reports[0].reason;

  state(1, arm_state_t::JOINT_FLAG_TORQUE_SATURATED);
  ASSERT_EQ(obs.reports.size(), 2u);
  EXPECT_EQ(obs.reports[1].status, lyapunov_report_t::CERT_NO_CERTIFICATE);
  EXPECT_NE(obs.reports[1].reason.find("joint 0 saturated"), std::string::npos)
      << obs.reports[1].reason;
  EXPECT_EQ(obs.commands.back().armed, 1) << "the law still commands; only the claim is withdrawn";

  state(3, 0);  // state 2 was lost
  EXPECT_EQ(controller.counters().states_missed, 1);
  EXPECT_EQ(obs.reports.back().status, lyapunov_report_t::CERT_CERTIFIED);
}

// Timed selections: a scenario event and a controller_select_t with apply_at_utime both take
// effect on the cycle of the first state at or after their time, so a lockstep run with them
// repeats bit for bit whatever the timing of the messages.
TEST(ControllerNodeMemq, ScheduledSelectionsTakeEffectAtTheirStateTime) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(1.0));
  ControllerNodeOptions o = controller_opts();
  ScheduledEvent ct;
  ct.kind = ScheduledEvent::Kind::kSelect;
  ct.at = 0.4;
  ct.law = "computed_torque";
  ct.parameters = {{"kp", {100.0}}, {"kd", {20.0}}};
  ct.origin = "test: events[0]";
  ScheduledEvent goal;
  goal.kind = ScheduledEvent::Kind::kSetPoint;
  goal.at = 0.2;
  goal.set_point = {0.5, 0.25};
  goal.origin = "test: events[1]";
  o.schedule = {ct, goal};  // out of time order on purpose
  ControllerNode controller(lcm, robot, o);
  Observer obs(lcm);
  bool sent = false;
  obs.script = [&](const arm_state_t& s) {
    // Sent early (at t = 0.1 s) for t = 0.7 s: held, answered SCHEDULED now, ACCEPTED then.
    if (s.seq == 100 && !sent) {
      obs.select(7, "pd_gravity", {{"kp", {20.0, 10.0}}, {"kd", {3.0, 0.5}}}, 700'000);
      sent = true;
    }
  };
  EXPECT_EQ(plant.run(), 0);
  obs.script = nullptr;
  while (lcm.handleTimeout(0) > 0) {
  }
  // The law that computed each command: pd_gravity, computed_torque from the state at 0.4 s,
  // pd_gravity again from the state at 0.7 s (utime is exact: k dt in integer microseconds).
  ASSERT_GT(obs.commands.size(), 900u);
  for (const auto& c : obs.commands) {
    const char* expected = c.utime < 400'000   ? "pd_gravity"
                           : c.utime < 700'000 ? "computed_torque"
                                               : "pd_gravity";
    ASSERT_EQ(c.law_name, expected) << "command at utime " << c.utime;
  }
  bool saw_scheduled = false, saw_accepted = false;
  for (const auto& st : obs.statuses) {
    if (st.last_request_id == 7 && st.last_request_sender_id == kTool) {
      if (st.last_request_result == controller_status_t::RESULT_SCHEDULED) {
        saw_scheduled = true;
        EXPECT_GE(st.num_scheduled, 1);
      }
      if (st.last_request_result == controller_status_t::RESULT_ACCEPTED) saw_accepted = true;
    }
  }
  EXPECT_TRUE(saw_scheduled);
  EXPECT_TRUE(saw_accepted);
  EXPECT_EQ(obs.statuses.back().num_scheduled, 0);
  EXPECT_EQ(controller.law_switch().num_swaps(), 3);  // the initial law, and two swaps
  // The set point of t = 0.2 s is the reference from then on: the arm ends there (1e-2 rad:
  // pd_gravity's slowest decay rate is ~4/s, and 0.3 s of it follows the computed-torque leg).
  const arm_state_t& last = obs.states.back();
  EXPECT_NEAR(last.q[0], 0.5, 2e-2);
  EXPECT_NEAR(last.q[1], 0.25, 2e-2);
}

// Realtime: a state's utime is wall time, its sim_utime the plant's time since its start. A
// scenario event is in scenario time, so it is due by sim_utime (the set point of t = 5 ms at
// the state of seq 5, not at the first state, whose wall time is long past 5 ms); a
// controller_select_t's apply_at_utime stays on the state clock (wall time). States are sent by
// the test, one per 1 ms of sim time, so every index is exact.
TEST(ControllerNodeMemq, RealtimeScenarioEventsAreDueBySimTimeAndRequestsByStateTime) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  ControllerNodeOptions o = controller_opts();
  o.clock = ControllerClock::kRealtime;
  o.state_timeout = 100.0;  // [s] no timeout between the test's states
  o.status_period = 100.0;
  o.set_point = {0.25, -0.5};
  ScheduledEvent goal;
  goal.kind = ScheduledEvent::Kind::kSetPoint;
  goal.at = 0.005;  // [s] sim time: the state of seq 5
  goal.set_point = {0.5, 0.25};
  goal.origin = "test: events[0]";
  ScheduledEvent ct;
  ct.kind = ScheduledEvent::Kind::kSelect;
  ct.at = 0.008;  // [s] sim time: the state of seq 8
  ct.law = "computed_torque";
  ct.parameters = {{"kp", {100.0}}, {"kd", {20.0}}};
  ct.origin = "test: events[1]";
  o.schedule = {goal, ct};
  ControllerNode controller(lcm, robot, o);
  Observer obs(lcm);
  constexpr std::int64_t kWall = 1'798'135'700'000'000;  // [us] a wall-clock utime
  auto send_state = [&](std::int64_t seq) {
    arm_state_t s = two_link_state(seq);
    s.utime = kWall + 1000 * seq;  // sim_utime stays 1 ms x seq
    lcm.publish(std::string(kPrefix) + "/ARM_STATE", &s);
    while (lcm.handleTimeout(0) > 0) {
    }
  };
  send_state(0);
  // A request for the state 12 ms of wall time after the first one, sent ahead of it.
  obs.select(3, "pd_gravity", {{"kp", {20.0, 10.0}}, {"kd", {3.0, 0.5}}}, kWall + 12'000);
  while (lcm.handleTimeout(0) > 0) {
  }
  for (std::int64_t k = 1; k < 16; ++k) send_state(k);
  ASSERT_EQ(obs.commands.size(), 16u);
  ASSERT_EQ(obs.reports.size(), 16u);
  for (std::size_t k = 0; k < obs.reports.size(); ++k) {
    const lyapunov_report_t& r = obs.reports[k];
    ASSERT_EQ(r.num_joints, 2) << "state " << k;
    // Exact: the set point is copied, not computed.
    EXPECT_EQ(r.q_desired[0], k < 5 ? 0.25 : 0.5) << "state " << k;
    const char* law = k < 8 ? "pd_gravity" : k < 12 ? "computed_torque" : "pd_gravity";
    EXPECT_EQ(obs.commands[k].law_name, law) << "state " << k;
  }
}

// --lyapunov-every 10: one report per 10 cycles, on states 0, 10, 20, ..., with V' differenced
// over those 10 cycles (NaN on the first report only).
TEST(ControllerNodeMemq, LyapunovReportsCanBeThinnedOut) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(0.5));
  ControllerNodeOptions o = controller_opts();
  o.lyapunov_every = 10;
  ControllerNode controller(lcm, robot, o);
  Observer obs(lcm);
  obs.set_point(kGoal);
  EXPECT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(obs.reports.size(), 51u);  // states 0, 10, ..., 500
  for (std::size_t i = 0; i < obs.reports.size(); ++i) {
    const auto& r = obs.reports[i];
    EXPECT_EQ(r.state_seq, static_cast<std::int64_t>(10 * i));
    if (i == 0) {
      EXPECT_TRUE(std::isnan(r.vdot_measured));
    } else {
      ASSERT_TRUE(std::isfinite(r.vdot_measured)) << i;
    }
  }
  ControllerNodeOptions bad = controller_opts();
  bad.lyapunov_every = 0;
  EXPECT_THROW(ControllerNode(lcm, robot, bad), std::invalid_argument);
}

// q_d travels in every report, whatever the reference came from: the set point of the options
// (the command line's --set-point, or the scenario file's controller.set_point, which never goes
// on ARM_REFERENCE), then a one-knot reference from the bus. Exact: the report copies the doubles
// the law was given.
TEST(ControllerNodeMemq, LyapunovReportsCarryTheJointReferenceTheLawWasGiven) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(0.5));
  ControllerNodeOptions o = controller_opts();
  o.set_point = {0.25, -0.5};
  ControllerNode controller(lcm, robot, o);
  Observer obs(lcm);
  obs.script = [&](const arm_state_t& s) {
    if (s.seq == 200) obs.set_point(kGoal);
  };
  EXPECT_EQ(plant.run(), 0);
  obs.script = nullptr;
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(obs.reports.size(), 501u);
  std::size_t from_options = 0, from_bus = 0;
  for (const auto& r : obs.reports) {
    ASSERT_EQ(r.num_joints, 2);
    ASSERT_EQ(r.q_desired.size(), 2u);
    ASSERT_EQ(r.qd_desired, (std::vector<double>{0.0, 0.0}));
    if (r.q_desired == std::vector<double>{0.25, -0.5}) {
      ++from_options;
      EXPECT_LE(r.state_seq, 201) << "the bus's set point replaced the options' one";
    } else {
      ASSERT_EQ(r.q_desired, (std::vector<double>{kGoal[0], kGoal[1]})) << r.state_seq;
      EXPECT_GT(r.state_seq, 200);
      ++from_bus;
    }
  }
  EXPECT_GE(from_options, 200u);
  EXPECT_GE(from_bus, 299u);
}

// The controller's robot file has every inertial parameter at half the plant's (a wrong robot
// file): computed torque believes its model exact and claims V' = -e'^T Kd e'. LYAPUNOV says
// CERT_VIOLATED with the numbers within 1 s of the start (measured 0.44 s; the error starts at
// 1 rad on joint 1 and the wrong feed-forward needs a few hundred cycles to show in V).
TEST(ControllerNodeMemq, AWrongModelIsReportedAsACertificateViolation) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  model::RobotDescription wrong = robot;
  wrong.model = model::with_parameters(robot.model, 0.5 * model::parameters(robot.model));
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(1.0));
  ControllerNodeOptions o = controller_opts();
  o.law = "computed_torque";
  o.parameters = {{"kp", {100.0}}, {"kd", {20.0}}};
  ControllerNode controller(lcm, wrong, o);
  Observer obs(lcm);
  obs.set_point(kGoal);
  EXPECT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  const auto first = std::find_if(obs.reports.begin(), obs.reports.end(), [](const auto& r) {
    return r.status == lyapunov_report_t::CERT_VIOLATED;
  });
  ASSERT_NE(first, obs.reports.end()) << "no violation reported";
  EXPECT_LT(first->utime, 1'000'000);
  EXPECT_NE(first->reason.find("V' measured"), std::string::npos) << first->reason;
  EXPECT_TRUE(std::isfinite(first->vdot_tolerance));
  EXPECT_GT(controller.counters().lyapunov_violations, 0);
  std::cout << "wrong model: first violation at t = " << static_cast<double>(first->utime) * 1e-6
            << " s: " << first->reason << "\n";
}

// Realtime: a state's utime is wall time (here 1.8e9 s after 1970), its sim_utime the plant's
// time since its start. The certificate's reasons give times since the plant started: the
// wrong-model violation of the test above, with the states stamped as a realtime plant stamps
// them (the test steps the plant library on each command), names a time under 1 s, not the
// wall clock's 1.8e9 s. Tolerance: the bound 1 s is the lockstep run's own (first violation
// 0.44 s into it), nine orders of magnitude from the epoch.
TEST(ControllerNodeMemq, RealtimeCertificateReasonsGiveTimeSinceThePlantStarted) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  model::RobotDescription wrong = robot;
  wrong.model = model::with_parameters(robot.model, 0.5 * model::parameters(robot.model));
  ControllerNodeOptions o = controller_opts();
  o.clock = ControllerClock::kRealtime;
  o.state_timeout = 100.0;  // [s] no timeout between the test's states
  o.status_period = 100.0;
  o.law = "computed_torque";
  o.parameters = {{"kp", {100.0}}, {"kd", {20.0}}};
  ControllerNode controller(lcm, wrong, o);
  Observer obs(lcm);
  obs.set_point(kGoal);
  plant::Plant arm(robot, rigid());
  constexpr std::int64_t kWall = 1'798'135'700'000'000;  // [us] a wall-clock utime
  for (std::int64_t k = 0; k <= 1000; ++k) {
    const plant::Measurement& y = arm.measurement();
    arm_state_t s = two_link_state(k);  // sim_utime 1 ms x k
    s.utime = kWall + 1000 * k;
    s.q.assign(y.q.data(), y.q.data() + 2);
    s.qd.assign(y.qd.data(), y.qd.data() + 2);
    lcm.publish(std::string(kPrefix) + "/ARM_STATE", &s);
    while (lcm.handleTimeout(0) > 0) {
    }
    ASSERT_EQ(obs.commands.size(), static_cast<std::size_t>(k + 1));
    const auto& c = obs.commands.back().value;
    arm.step({plant::InputMode::kTorque, Eigen::Vector2d(c[0], c[1])});
  }
  const auto first = std::find_if(obs.reports.begin(), obs.reports.end(), [](const auto& r) {
    return r.status == lyapunov_report_t::CERT_VIOLATED;
  });
  ASSERT_NE(first, obs.reports.end()) << "no violation reported";
  const auto at = first->reason.find("(t = ");
  ASSERT_NE(at, std::string::npos) << first->reason;
  const double t = std::stod(first->reason.substr(at + 5));
  std::cout << "realtime, wrong model: " << first->reason << "\n";
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, 1.0);
}

// The on-line Theorem 4 envelope: pd_tracking on the 1-DOF arm (kp = M: natural frequency
// 1 rad/s, zeta = 0.7 sqrt(M)) follows a cubic-interpolated 0.5 rad, 0.2 rad/s sine (knots every
// 0.1 s carrying q and q'). Every LYAPUNOV report carries the envelope (Theorem 4, delta_0 from
// the trajectory's declared bound 0.1 rad/s), is certified, and the error is inside it. With
// the bound understated 30 times, the error leaves the envelope and the report says
// CERT_VIOLATED naming it.
TEST(ControllerNodeMemq, TrackingReportsTheTheorem4EnvelopeAndAViolationOfIt) {
  for (const bool honest : {true, false}) {
    lcm::LCM lcm("memq://");
    const auto robot =
        model::load_robot("pendulum_1dof", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
    model::Data d(robot.model);
    const double m = model::mass_matrix(robot.model, d, Eigen::VectorXd::Zero(1))(0, 0);
    plant::PlantNode plant(lcm, robot, rigid(), plant_opts(20.0));
    ControllerNodeOptions o = controller_opts();
    o.law = "pd_tracking";
    o.parameters = {{"kp", {m}}, {"kd", {2.0 * std::sqrt(m) * 0.7 * std::sqrt(m)}}};
    o.envelope_domain = 50.0;
    o.lyapunov_every = 10;
    ControllerNode controller(lcm, robot, o);
    Observer obs(lcm);
    reference_trajectory_t t;
    t.utime = 0;
    t.sender_id = kTool;
    t.seq = 0;
    t.trajectory_id = 1;
    t.version = 0;
    t.plan_request_id = 0;
    t.start_utime = 0;
    t.interpolation = reference_trajectory_t::INTERP_CUBIC;
    t.qd_norm_bound = honest ? 0.1 : 0.1 / 30.0;
    t.num_joints = 1;
    t.joint_names = {robot.model.bodies[0].joint.name};
    for (int k = 0; k <= 210; ++k) {
      arm_msgs::reference_knot_t kn;
      kn.t = 0.1 * k;
      kn.num_joints = 1;
      kn.q = {0.5 * std::sin(0.2 * kn.t)};
      kn.qd = {0.1 * std::cos(0.2 * kn.t)};
      kn.qdd = {-0.02 * std::sin(0.2 * kn.t)};
      t.knots.push_back(kn);
    }
    t.num_knots = static_cast<std::int32_t>(t.knots.size());
    lcm.publish(std::string(kPrefix) + "/ARM_REFERENCE", &t);
    EXPECT_EQ(plant.run(), 0);
    while (lcm.handleTimeout(0) > 0) {
    }
    ASSERT_GT(obs.reports.size(), 1000u);
    int violated = 0;
    for (const auto& r : obs.reports) {
      ASSERT_TRUE(std::isfinite(r.error_bound)) << r.reason;
      if (r.state_seq == 0) continue;  // the plant's first state is its fallback's (withdrawn)
      if (honest) {
        ASSERT_EQ(r.status, lyapunov_report_t::CERT_CERTIFIED) << r.reason;
        ASSERT_LE(r.error_norm, r.error_bound);
      } else if (r.status == lyapunov_report_t::CERT_VIOLATED) {
        if (violated++ == 0) {
          EXPECT_NE(r.reason.find("outside the envelope"), std::string::npos) << r.reason;
          std::cout << "understated delta_0: " << r.reason << "\n";
        }
      }
    }
    if (!honest) {
      EXPECT_GT(violated, 0);
    }
  }
}

TEST(ControllerNodeMemq, BadScheduledEventsAreErrorsNamingTheirOrigin) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  auto expect_error = [&](const ScheduledEvent& e, const std::string& text) {
    ControllerNodeOptions o = controller_opts();
    o.schedule = {e};
    try {
      ControllerNode c(lcm, robot, o);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& x) {
      EXPECT_NE(std::string(x.what()).find("scn.yaml: events[3]"), std::string::npos) << x.what();
      EXPECT_NE(std::string(x.what()).find(text), std::string::npos) << x.what();
    }
  };
  ScheduledEvent e;
  e.origin = "scn.yaml: events[3]";
  e.law = "no_such_law";
  expect_error(e, "unknown law 'no_such_law'");
  e.law = "pd_gravity";
  e.parameters = {{"kp", {-1.0, 1.0}}};
  expect_error(e, "kp");
  e.parameters = {};
  e.at = -1.0;
  expect_error(e, ">= 0");
  e.at = 1.0;
  e.kind = ScheduledEvent::Kind::kSetPoint;
  e.set_point = {1.0};
  expect_error(e, "1 entries");
}

// Runs `law` on the 2-link holding q = (0.3, 0.5) rad at rest for `duration` s, the plant
// announcing `payload_mass` kg 0.26 m along the last body at t = 2 s (none if 0; the
// adaptive_payload_2link scenario's posture and payload); the controller's robot file is
// `controller_robot`.
std::vector<lyapunov_report_t> hold_at_rest(const std::string& law, const ParameterValues& gains,
                                            double payload_mass, double duration,
                                            const model::RobotDescription& controller_robot,
                                            std::vector<arm_state_t>* states = nullptr) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNodeOptions po = plant_opts(duration);
  po.initial_q = {0.3, 0.5};
  if (payload_mass > 0.0) {
    po.payloads.push_back({Eigen::Vector3d(0.0, 0.0, -0.26), 2.0, payload_mass, "test"});
  }
  plant::PlantNode plant(lcm, robot, rigid(), po);
  ControllerNodeOptions o = controller_opts();
  o.law = law;
  o.parameters = gains;
  o.set_point = {0.3, 0.5};
  ControllerNode controller(lcm, controller_robot, o);
  Observer obs(lcm);
  EXPECT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  if (states != nullptr) *states = obs.states;
  return obs.reports;
}

// The measurement: computed torque holds the 2-link at rest; a 1 kg payload at t = 2 s
// makes it sag (measured 0.47 rad) and stay there. Before the payload every report is certified;
// after it none is (they used to alternate CERTIFIED and VIOLATED): the law's exact-model
// hypothesis is judged against the robot file plus the announced payload, so the reports say
// CERT_NO_CERTIFICATE naming the model difference. The commands are the law's as before (the
// sag is there).
TEST(ControllerNodeMemq, APayloadVoidsTheCertificateOfALawThatDoesNotKnowIt) {
  std::vector<arm_state_t> states;
  const auto reports = hold_at_rest("computed_torque", {{"kp", {100.0}}, {"kd", {20.0}}}, 1.0, 4.0,
                                    two_link(), &states);
  ASSERT_GT(reports.size(), 3000u);
  int certified_after = 0, after = 0;
  for (const auto& r : reports) {
    if (r.state_seq == 0) continue;  // the plant's first state is its fallback's (withdrawn)
    if (r.utime <= 2'000'000) {      // the state at 2 s is the last without the payload
      ASSERT_EQ(r.status, lyapunov_report_t::CERT_CERTIFIED) << r.utime << ": " << r.reason;
      continue;
    }
    ++after;
    certified_after += r.status == lyapunov_report_t::CERT_CERTIFIED ? 1 : 0;
    ASSERT_NE(r.status, lyapunov_report_t::CERT_CERTIFIED) << r.utime << ": " << r.reason;
    if (r.status == lyapunov_report_t::CERT_NO_CERTIFICATE) {
      ASSERT_NE(r.reason.find("differs from the robot's"), std::string::npos) << r.reason;
    }
  }
  EXPECT_GT(after, 1900);
  EXPECT_EQ(certified_after, 0);
  const double sag = std::hypot(states.back().q[0] - 0.3, states.back().q[1] - 0.5);
  std::cout << "1 kg payload under computed torque: sag " << sag << " rad, " << certified_after
            << " of " << after << " reports after it certified\n";
  EXPECT_GT(sag, 0.1) << "a law that does not know the payload cannot hold it";
}

// The same for pd_gravity, whose hypothesis is k-hat = k: the payload's gravity is not
// cancelled, and the reason says so.
TEST(ControllerNodeMemq, APayloadVoidsPdGravitysGravityHypothesis) {
  const auto reports =
      hold_at_rest("pd_gravity", controller_opts().parameters, 1.0, 3.0, two_link());
  for (const auto& r : reports) {
    if (r.state_seq == 0 || r.utime <= 2'000'000) continue;
    ASSERT_EQ(r.status, lyapunov_report_t::CERT_NO_CERTIFICATE) << r.utime << ": " << r.reason;
    ASSERT_NE(r.reason.find("gravity torque"), std::string::npos) << r.reason;
  }
}

// Theorem 3's only rest is the set point. The controller's robot file has link 2 half as heavy
// as the plant's: pd_gravity believes k-hat = k (no robot model tells it otherwise), its V' at
// rest is 0 as predicted, so the monitor sees nothing; the arm comes to rest away from q_d
// (0.044 rad measured). The rest detector (|q'| < 1e-3 rad/s for 0.5 s, |e| > 1e-2 rad) turns that
// into CERT_VIOLATED with the rest error in the reason.
TEST(ControllerNodeMemq, ARestAwayFromTheSetPointIsAViolation) {
  auto wrong = two_link();
  Eigen::VectorXd p = model::parameters(wrong.model);
  p.segment(model::kParametersPerBody, model::kParametersPerBody) *= 0.5;
  wrong.model = model::with_parameters(wrong.model, p);
  std::vector<arm_state_t> states;
  const auto reports =
      hold_at_rest("pd_gravity", controller_opts().parameters, 0.0, 5.0, wrong, &states);
  // The monitor flags the motion on and off (V' above -q'^T K2 q' while the gravity error moves
  // the arm, within its tolerance between); once the arm creeps below the rest speed the rest
  // detector speaks too, so from 2.5 s on every report is a violation (without the rest rule,
  // 1760 of these 2501 said CERT_CERTIFIED), 1760 naming the rest (measured).
  ASSERT_GT(reports.size(), 4900u);
  int at_rest = 0;
  for (const auto& r : reports) {
    if (r.utime < 2'500'000) continue;
    ASSERT_EQ(r.status, lyapunov_report_t::CERT_VIOLATED) << r.utime << ": " << r.reason;
    at_rest += r.reason.find("at rest away from its set point") != std::string::npos ? 1 : 0;
  }
  EXPECT_GT(at_rest, 500);
  const double e = std::hypot(states.back().q[0] - 0.3, states.back().q[1] - 0.5);
  std::cout << "wrong link-2 mass under pd_gravity: rest error " << e << " rad, " << at_rest
            << " reports name the rest\n";
}

// A reference held in steps (hold interpolation, two knots at different positions) is not
// continuously differentiable: no certificate, saying Theorem 4 does not apply (it used to be
// certified as a set point). A one-knot hold is a set point and stays certified (the first
// test).
TEST(ControllerNodeMemq, AReferenceHeldInStepsHasNoCertificate) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(1.0));
  ControllerNode controller(lcm, robot, controller_opts());
  Observer obs(lcm);
  reference_trajectory_t m = hold_reference(3, 0, {0.2, 0.1});
  m.knots.push_back(m.knots[0]);
  m.knots[1].t = 0.5;
  m.knots[1].q = {0.4, -0.1};
  m.num_knots = 2;
  lcm.publish(std::string(kPrefix) + "/ARM_REFERENCE", &m);
  EXPECT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_GT(obs.reports.size(), 900u);
  for (const auto& r : obs.reports) {
    if (r.state_seq == 0) continue;
    ASSERT_EQ(r.status, lyapunov_report_t::CERT_NO_CERTIFICATE) << r.reason;
    ASSERT_NE(r.reason.find("Theorem 4 does not apply"), std::string::npos) << r.reason;
  }
}

}  // namespace
}  // namespace arm::controller
