// PlantCore without a bus: decoded messages in, the messages it would publish out (in order)
// through a recording PlantPublisher, its clocks injected (the steady clock is a number the test
// sets, so the watchdog case needs no waiting). These are the arm-plant node's decisions;
// plant_node_memq_test checks the node's loop on the bus. The shipped planar_2link robot with
// its full actuator layer.
#include "plant_core.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "arm/model/dynamics.hpp"
#include "arm/model/loaders.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "torque_command.hpp"

namespace arm::plant {
namespace {

using arm_msgs::arm_command_t;
using arm_msgs::arm_state_t;
using arm_msgs::refusal_t;
using arm_msgs::sim_control_t;

constexpr std::int64_t kPlantSession = 4242;
constexpr std::int64_t kController = 77;
constexpr std::int64_t kTool = 99;  // the sim controls' sender
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Everything the core hands out.
struct Recorder final : PlantPublisher {
  std::vector<arm_state_t> states;
  int states_again = 0;
  std::vector<arm_msgs::plant_payload_t> payloads;
  std::vector<std::size_t> payload_before_state;  // states published before each payload
  std::vector<refusal_t> refusals;
  bool state(const arm_state_t& s) override {
    states.push_back(s);
    return true;
  }
  void state_again() override { ++states_again; }
  void payload(const arm_msgs::plant_payload_t& m) override {
    payloads.push_back(m);
    payload_before_state.push_back(states.size());
  }
  void refusal(const refusal_t& m) override { refusals.push_back(m); }
};

model::RobotDescription two_link() {
  return model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
}

PlantOptions plant_options() {
  PlantOptions o;  // full actuator layer
  o.dt = 1e-3;
  o.fallback.kp = 30.0;  // [N m/rad] (plant_node_memq_test says why these gains)
  o.fallback.kd = 3.0;   // [N m s/rad]
  o.fallback.gravity = true;
  o.sensors.q_noise = 1e-5;
  o.sensors.seed = 11;
  return o;
}

// A core on a clock the test owns, and a controller that answers its states.
struct Rig {
  model::RobotDescription robot = two_link();
  model::Data data{robot.model};
  Recorder out;
  double now = 0.0;  // [s] the core's steady clock
  PlantCore core;
  std::int64_t command_seq = -1;
  std::int64_t sim_seq = 0;

  explicit Rig(const PlantCoreOptions& o)
      : core(robot, plant_options(), o,
             PlantCoreChannels{"arm1/ARM_COMMAND", "arm1/SIM_CONTROL", "arm1/ARM_OBJECTIVE"},
             PlantClocks{[this] { return now; }, [] { return std::int64_t{1'000'000}; }}, out) {}

  // An armed gravity-holding command answering state `s`.
  arm_command_t command(const arm_state_t& s, bool armed = true) {
    const Eigen::Map<const Eigen::VectorXd> q(s.q.data(), s.num_joints);
    const Eigen::VectorXd tau = model::gravity(robot.model, data, q);
    return testing::torque_command(s, tau, kController, ++command_seq, armed, "hold");
  }
  // Answers the newest state, then does what the node's lockstep poll does.
  void answer() {
    core.command(command(out.states.back()));
    poll();
  }
  void poll() { ASSERT_TRUE(core.step_if_answered()) << core.error(); }
  void sim(std::int32_t action, std::int32_t steps = 0, std::vector<double> q = {},
           std::vector<double> qd = {}, double payload_mass = 0.0,
           const Eigen::Vector3d& payload_com = Eigen::Vector3d::Zero()) {
    sim_control_t m{};
    m.sender_id = kTool;
    m.seq = ++sim_seq;
    m.request_id = sim_seq;
    m.action = action;
    m.step_count = steps;
    m.num_joints = static_cast<std::int32_t>(q.size());
    m.q = std::move(q);
    m.qd = std::move(qd);
    m.payload_mass = payload_mass;
    for (int k = 0; k < 3; ++k) m.payload_com[k] = payload_com[k];
    core.sim_control(m);
    poll();
  }
  [[nodiscard]] std::vector<int> refusal_codes() const {
    std::vector<int> codes;
    for (const auto& r : out.refusals) codes.push_back(r.reason_code);
    return codes;
  }
};

PlantCoreOptions lockstep() {
  PlantCoreOptions o;
  o.clock = ClockMode::kLockstep;
  o.sender_id = kPlantSession;
  o.log = nullptr;
  return o;
}

// Pause holds an answered state until ACTION_STEP grants steps; reset and set-state publish
// their state at once (no step, RESET and NO_COMMAND flags); every bad request is refused with
// its reason and changes nothing. Exact comparisons of flags, counts and seqs (no tolerance);
// positions within 1e-4 rad (ten times q_noise, 1e-5 rad).
TEST(PlantCore, SimControlPausesStepsResetsAndSetsTheStateAndRefusesBadRequests) {
  Rig rig(lockstep());
  const auto& st = rig.out.states;
  ASSERT_TRUE(rig.core.publish_state());
  rig.answer();  // state 1
  rig.answer();  // state 2
  ASSERT_EQ(st.size(), 3u);
  rig.sim(sim_control_t::ACTION_STEP, 1);  // refused: not paused
  rig.sim(sim_control_t::ACTION_PAUSE);
  rig.sim(sim_control_t::ACTION_STEP, 0);  // refused: step_count < 1
  rig.answer();                            // held: paused
  EXPECT_EQ(st.size(), 3u) << "a paused plant stepped";
  EXPECT_TRUE(rig.core.answered());
  rig.sim(sim_control_t::ACTION_STEP, 3);  // three steps: states 3, 4, 5
  rig.answer();
  rig.answer();
  ASSERT_EQ(st.size(), 6u);
  rig.answer();  // held: the budget is spent
  EXPECT_EQ(st.size(), 6u);
  rig.sim(sim_control_t::ACTION_RESUME);  // state 6: the held answer is applied
  ASSERT_EQ(st.size(), 7u);
  rig.answer();                          // 7
  rig.answer();                          // 8
  rig.sim(sim_control_t::ACTION_RESET);  // state 9 at once
  ASSERT_EQ(st.size(), 10u);
  rig.answer();                                                          // 10
  rig.answer();                                                          // 11
  rig.answer();                                                          // 12
  rig.sim(sim_control_t::ACTION_SET_STATE, 0, {0.1, kNaN}, {0.0, 0.0});  // NaN
  rig.sim(sim_control_t::ACTION_SET_STATE, 0, {0.1}, {0.0});             // count
  rig.sim(sim_control_t::ACTION_SET_STATE, 0, {0.1, 4.0}, {0.0, 0.0});   // q2 > pi
  rig.sim(42);                                                           // action
  EXPECT_EQ(st.size(), 13u) << "a refused request published a state";
  rig.sim(sim_control_t::ACTION_SET_STATE, 0, {0.25, -0.5}, {0.0, 0.0});  // state 13
  ASSERT_EQ(st.size(), 14u);

  for (int k : {3, 4, 5})
    EXPECT_TRUE(st[static_cast<std::size_t>(k)].arm_flags & arm_state_t::ARM_FLAG_PAUSED);
  EXPECT_FALSE(st[6].arm_flags & arm_state_t::ARM_FLAG_PAUSED);
  EXPECT_EQ(st[5].step_count, 5);
  EXPECT_EQ(st[9].step_count, st[8].step_count);
  EXPECT_EQ(st[9].sim_utime, st[8].sim_utime);  // sim time does not go back
  EXPECT_TRUE(st[9].arm_flags & arm_state_t::ARM_FLAG_RESET);
  EXPECT_TRUE(st[9].arm_flags & arm_state_t::ARM_FLAG_NO_COMMAND);
  EXPECT_TRUE(st[9].arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK);
  EXPECT_EQ(st[9].last_command_seq, -1);
  EXPECT_NEAR(st[9].q[0], 0.0, 1e-4);  // the initial q
  EXPECT_NEAR(st[9].q[1], 0.0, 1e-4);
  EXPECT_FALSE(st[10].arm_flags & arm_state_t::ARM_FLAG_RESET);
  EXPECT_FALSE(st[10].arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK);  // re-armed on 9
  EXPECT_TRUE(st[13].arm_flags & arm_state_t::ARM_FLAG_RESET);
  EXPECT_NEAR(st[13].q[0], 0.25, 1e-4);
  EXPECT_NEAR(st[13].q[1], -0.5, 1e-4);
  EXPECT_EQ(st[13].step_count, st[12].step_count);

  for (const auto& r : rig.out.refusals) {
    EXPECT_EQ(r.channel, "arm1/SIM_CONTROL");
    EXPECT_EQ(r.type_name, "sim_control_t");
    EXPECT_EQ(r.offending_sender_id, kTool);
  }
  EXPECT_EQ(rig.refusal_codes(),
            (std::vector<int>{refusal_t::REASON_NOT_ALLOWED, refusal_t::REASON_OUT_OF_RANGE,
                              refusal_t::REASON_NOT_FINITE, refusal_t::REASON_SIZE_MISMATCH,
                              refusal_t::REASON_OUT_OF_RANGE, refusal_t::REASON_UNKNOWN_CODE}));
  const PlantNodeSummary s = rig.core.summary();
  EXPECT_EQ(s.sim_controls_refused, 6);
  EXPECT_EQ(s.sim_controls_applied, 5);          // pause, step 3, resume, reset, set state
  EXPECT_EQ(st.back().num_commands_refused, 0);  // sim-control refusals are not command refusals
}

// A sim control whose seq is not above the last one accepted from its sender is refused as
// stale, and a sender id or request id <= 0 as out of range; none of them pauses the plant.
TEST(PlantCore, StaleOrAnonymousSimControlsAreRefused) {
  Rig rig(lockstep());
  ASSERT_TRUE(rig.core.publish_state());
  rig.sim(sim_control_t::ACTION_RESUME);  // seq 1, accepted
  sim_control_t m{};
  m.sender_id = kTool;
  m.seq = 1;  // again
  m.request_id = 5;
  m.action = sim_control_t::ACTION_PAUSE;
  rig.core.sim_control(m);
  m.seq = 2;
  m.sender_id = 0;
  rig.core.sim_control(m);
  m.sender_id = kTool;
  m.request_id = 0;
  rig.core.sim_control(m);
  EXPECT_EQ(rig.refusal_codes(),
            (std::vector<int>{refusal_t::REASON_STALE, refusal_t::REASON_OUT_OF_RANGE,
                              refusal_t::REASON_OUT_OF_RANGE}));
  rig.answer();
  ASSERT_EQ(rig.out.states.size(), 2u);
  EXPECT_FALSE(rig.out.states[1].arm_flags & arm_state_t::ARM_FLAG_PAUSED);
}

// Lockstep commands: one before the first state is refused (the start guard), an undecodable
// one is refused before the gate, the answer to the pending state steps once, its re-send is
// ignored without a refusal, and the refusals raise ARM_FLAG_INVALID_COMMAND and
// num_commands_refused in the next state only.
TEST(PlantCore, LockstepStepsOncePerAcceptedAnswerAndFlagsRefusedCommands) {
  Rig rig(lockstep());
  const auto& st = rig.out.states;
  arm_state_t none{};  // answering nothing: the plant has published no state yet
  none.seq = 0;
  none.sender_id = kPlantSession;
  none.num_joints = 2;
  none.q = {0.0, 0.0};
  rig.core.command(rig.command(none));
  rig.core.command_undecodable("fingerprint 0x1 is not arm_command_t's");
  ASSERT_TRUE(rig.core.publish_state());
  ASSERT_EQ(rig.out.refusals.size(), 2u);
  EXPECT_EQ(rig.out.refusals[0].reason_code, refusal_t::REASON_NOT_ALLOWED);
  EXPECT_EQ(rig.out.refusals[1].reason_code, refusal_t::REASON_DECODE_FAILED);
  EXPECT_EQ(rig.out.refusals[1].channel, "arm1/ARM_COMMAND");
  EXPECT_EQ(rig.out.refusals[1].num_refused, 2);  // counted per channel
  EXPECT_TRUE(st[0].arm_flags & arm_state_t::ARM_FLAG_INVALID_COMMAND);
  EXPECT_EQ(st[0].num_commands_refused, 2);

  const arm_command_t c = rig.command(st[0]);
  rig.core.command(c);
  rig.poll();
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(st[1].step_count, 1);
  EXPECT_EQ(st[1].last_command_seq, c.seq);
  EXPECT_FALSE(st[1].arm_flags & arm_state_t::ARM_FLAG_INVALID_COMMAND);
  rig.core.command(c);  // a re-send of the accepted answer
  rig.poll();
  EXPECT_EQ(st.size(), 2u) << "a re-sent answer stepped the plant again";
  EXPECT_EQ(rig.out.refusals.size(), 2u) << "a re-sent answer was refused";
  EXPECT_EQ(rig.core.summary().commands_ignored, 1);
  EXPECT_EQ(rig.core.summary().commands_refused, 2);
}

// Lockstep re-sends: an unanswered state goes out again once resend_interval has passed on the
// core's clock, not before; the duration ends the run after its last step.
TEST(PlantCore, LockstepResendsAnUnansweredStateAfterTheIntervalAndStopsAtTheDuration) {
  PlantCoreOptions o = lockstep();
  o.resend_interval = 0.05;
  o.duration = 0.002;  // two steps
  Rig rig(o);
  ASSERT_TRUE(rig.core.publish_state());
  rig.now = 0.049;
  EXPECT_EQ(rig.core.poll_lockstep(), PlantCore::Lockstep::kWaiting);
  EXPECT_EQ(rig.out.states_again, 0);
  rig.now = 0.051;
  EXPECT_EQ(rig.core.poll_lockstep(), PlantCore::Lockstep::kWaiting);
  EXPECT_EQ(rig.out.states_again, 1);
  rig.core.command(rig.command(rig.out.states.back()));
  EXPECT_EQ(rig.core.poll_lockstep(), PlantCore::Lockstep::kStepped);
  rig.core.command(rig.command(rig.out.states.back()));
  EXPECT_EQ(rig.core.poll_lockstep(), PlantCore::Lockstep::kStepped);
  EXPECT_EQ(rig.core.poll_lockstep(), PlantCore::Lockstep::kDone);
  EXPECT_EQ(rig.out.states.size(), 3u);
  EXPECT_EQ(rig.core.summary().state_resends, 1);
}

// Realtime watchdog on the injected clock: no trip while the last accepted command is younger
// than the timeout (0.1 s), a trip at the first tick after it (the fallback holds the arm and
// every state carries ARM_FLAG_WATCHDOG_FALLBACK), an armed command computed from a state before
// the trip is refused, and one answering a state that shows the fallback re-arms.
TEST(PlantCore, RealtimeWatchdogTripsAfterTheTimeoutAndNeedsAReArm) {
  PlantCoreOptions o;
  o.clock = ClockMode::kRealtime;
  o.watchdog_timeout = 0.1;
  o.max_command_age = 0.0;  // the late-command rule is the gate's test's
  o.log = nullptr;
  Rig rig(o);
  const auto& st = rig.out.states;
  ASSERT_TRUE(rig.core.publish_state());
  rig.core.command(rig.command(st[0]));  // armed, at t = 0
  rig.now = 0.05;
  ASSERT_TRUE(rig.core.realtime_tick());
  EXPECT_FALSE(st.back().arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK);
  const arm_state_t before = st.back();
  rig.now = 0.1001;
  ASSERT_TRUE(rig.core.realtime_tick());
  EXPECT_EQ(rig.core.summary().watchdog_trips, 1);
  EXPECT_TRUE(st.back().arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK);
  rig.core.command(rig.command(before));  // from before the trip
  ASSERT_EQ(rig.out.refusals.size(), 1u);
  EXPECT_EQ(rig.out.refusals[0].reason_code, refusal_t::REASON_NOT_ALLOWED);
  EXPECT_EQ(rig.out.refusals[0].field, "armed");
  ASSERT_TRUE(rig.core.realtime_tick());
  EXPECT_TRUE(st.back().arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK);
  rig.core.command(rig.command(st.back()));  // shows the fallback: re-arms
  ASSERT_TRUE(rig.core.realtime_tick());
  EXPECT_FALSE(st.back().arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK);
  EXPECT_EQ(rig.core.summary().watchdog_trips, 1);
}

// Bad payloads over SIM_CONTROL are refused naming the field and change nothing; a good one is
// applied and announced before the next state, with the request that set it.
TEST(PlantCore, PayloadRequestsAreCheckedAppliedAndAnnouncedBeforeTheNextState) {
  Rig rig(lockstep());
  ASSERT_TRUE(rig.core.publish_state());
  ASSERT_EQ(rig.out.payloads.size(), 1u);  // the first state carries the payload in force (none)
  EXPECT_EQ(rig.out.payload_before_state[0], 0u);
  rig.sim(sim_control_t::ACTION_SET_PAYLOAD, 0, {}, {}, -0.1);  // negative
  rig.sim(sim_control_t::ACTION_SET_PAYLOAD, 0, {}, {}, kNaN);  // not finite
  rig.sim(sim_control_t::ACTION_SET_PAYLOAD, 0, {}, {}, 0.5, Eigen::Vector3d(0.0, 3.0, 0.0));
  EXPECT_EQ(rig.core.plant().payload().mass, 0.0);
  rig.sim(sim_control_t::ACTION_SET_PAYLOAD, 0, {}, {}, 0.7, Eigen::Vector3d(0.1, 0.0, 0.02));
  rig.answer();
  ASSERT_EQ(rig.out.refusals.size(), 3u);
  EXPECT_EQ(rig.out.refusals[0].field, "payload_mass");
  EXPECT_EQ(rig.out.refusals[1].field, "payload_mass");
  EXPECT_EQ(rig.out.refusals[1].reason_code, refusal_t::REASON_NOT_FINITE);
  EXPECT_EQ(rig.out.refusals[2].field, "payload_com");
  EXPECT_EQ(rig.core.plant().payload().mass, 0.7);
  ASSERT_EQ(rig.out.payloads.size(), 2u);
  EXPECT_EQ(rig.out.payloads[1].mass, 0.7);
  EXPECT_EQ(rig.out.payloads[1].request_id, rig.sim_seq);
  EXPECT_EQ(rig.out.payloads[1].request_sender_id, kTool);
  EXPECT_EQ(rig.out.payload_before_state[1], 1u);  // before state 1
}

// The scenario's objective and task events after t = 0 change the plant's obstacles at a fixed
// step (the first from a state at or after their time), whatever arrives on the bus: an event
// at 0.010 s is in force for the step from state 10, one at 0.020 s (no obstacles) for the step
// from state 20; a bad event is refused at construction naming its origin. Exact comparisons.
TEST(PlantCore, ObstacleEventsChangeTheWorldAtTheFirstStepFromTheirTime) {
  PlantCoreOptions o = lockstep();
  ContactObstacle ball;
  ball.id = 4;
  ball.name = "ball";
  ball.shape.kind = model::Shape::Kind::kSphere;
  ball.shape.size = Eigen::Vector3d(0.05, 0.0, 0.0);
  ball.shape.origin.translation() = Eigen::Vector3d(0.0, 0.4, 0.6);
  o.obstacle_events.push_back({0.020, 2, 0, {}, "test: events[2]"});
  o.obstacle_events.push_back({0.010, 1, 0, {ball}, "test: events[1]"});  // any order
  Rig rig(o);
  ASSERT_TRUE(rig.core.publish_state());
  std::vector<std::size_t> counts;  // obstacles in force after each step
  for (int k = 0; k < 25; ++k) {
    rig.answer();
    counts.push_back(rig.core.plant().obstacles().size());
  }
  for (int k = 0; k < 25; ++k) {  // the step from state k is step k + 1
    EXPECT_EQ(counts[static_cast<std::size_t>(k)], k >= 10 && k < 20 ? 1u : 0u) << "step " << k + 1;
  }
  EXPECT_EQ(rig.core.summary().obstacle_changes, 2);

  PlantCoreOptions bad = lockstep();
  bad.obstacle_events.push_back({-1.0, 1, 0, {ball}, "test: events[5]"});
  try {
    Rig r(bad);
    FAIL() << "accepted an event at -1 s";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("test: events[5]"), std::string::npos) << e.what();
  }
}

// The nonce: the one given (armlog resim passes the logged start's), else fixed for lockstep
// with a fixed sender id, else random.
TEST(PlantCore, TheNonceIsTheGivenOneOrFixedOnlyForLockstepWithAFixedSenderId) {
  const auto robot = two_link();
  Recorder out;
  const PlantClocks clocks{[] { return 0.0; }, [] { return std::int64_t{0}; }};
  const PlantCoreChannels ch{"a/ARM_COMMAND", "a/SIM_CONTROL", "a/ARM_OBJECTIVE"};
  PlantCore given(robot, plant_options(), lockstep(), ch, clocks, out, 12345);
  EXPECT_EQ(given.nonce(), 12345);
  PlantCore fixed(robot, plant_options(), lockstep(), ch, clocks, out);
  PlantCore fixed2(robot, plant_options(), lockstep(), ch, clocks, out);
  EXPECT_EQ(fixed.nonce(), fixed2.nonce());
  EXPECT_EQ(fixed.nonce(),
            fixed_session_nonce(kPlantSession, fixed.plant(), Eigen::VectorXd::Zero(2)));
  PlantCoreOptions rt = lockstep();
  rt.clock = ClockMode::kRealtime;
  PlantCore random1(robot, plant_options(), rt, ch, clocks, out);
  PlantCore random2(robot, plant_options(), rt, ch, clocks, out);
  EXPECT_NE(random1.nonce(), random2.nonce());  // 2^-64 to collide
}

}  // namespace
}  // namespace arm::plant
