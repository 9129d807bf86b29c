// The arm-plant node's loop in-process over memq:// with a scripted test controller on the same
// lcm::LCM: the node's run() dispatches the controller's state callbacks, the controller answers
// by publishing on the same bus. Uses the real arm_plant library (Bullet) and the shipped
// planar_2link robot with its full actuator layer (motors, inductance, flexible transmissions,
// friction, saturation). The decisions alone (sim control, command rules, the watchdog on an
// injected clock) are plant_core_test's; these cases are about the loop and the bus.
// Wall clock (label wallclock): the cases run in lockstep but one, the realtime watchdog, which
// is about the watchdog's time: its latency bound (the timeout + 1 ms + 25 ms) is strict.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <limits>
#include <map>
#include <optional>
#include <vector>

#include "arm/messages/decode.hpp"
#include "arm/messages/message_auth.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/kinematics.hpp"
#include "arm/model/loaders.hpp"
#include "arm/planner/objective_wire.hpp"
#include "arm/task/objective.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "plant_node.hpp"
#include "torque_command.hpp"

namespace arm::plant {
namespace {

using arm_msgs::arm_command_t;
using arm_msgs::arm_state_t;
using arm_msgs::refusal_t;
using arm_msgs::sim_control_t;

constexpr std::int64_t kPlantSession = 4242;
constexpr std::int64_t kController = 77;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

model::RobotDescription two_link() {
  return model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
}

PlantOptions plant_options() {
  PlantOptions o;  // full actuator layer
  o.dt = 1e-3;
  // One scalar gain pair serves both joints, whose inertias differ 20-fold (M11 ~ 0.36, M22 ~
  // 0.017 kg m^2 at q = 0). kd is bounded by joint 2: the explicit damping term is stable only for
  // kd dt / M22 well below 1 (here 0.17). kp = 30 gives 9 rad/s on joint 1 and 40 rad/s on joint 2.
  o.fallback.kp = 30.0;  // [N m/rad]
  o.fallback.kd = 3.0;   // [N m s/rad]
  o.fallback.gravity = true;
  o.sensors.q_noise = 1e-5;  // reproducible random noise: lockstep must still repeat bit for bit
  o.sensors.seed = 11;
  return o;
}

// A controller on the bus: records every state (raw bytes and decoded) and every refusal, and
// lets a script answer each state.
struct TestController {
  lcm::LCM& lcm;
  std::string prefix;
  model::RobotDescription robot;
  model::Data data;
  std::int64_t seq = -1;
  std::vector<std::vector<std::uint8_t>> state_bytes;
  std::vector<arm_state_t> states;
  std::vector<refusal_t> refusals;
  std::function<void(const arm_state_t&)> script;

  TestController(lcm::LCM& l, const std::string& p, const model::RobotDescription& r)
      : lcm(l), prefix(p), robot(r), data(r.model) {
    lcm.subscribe(prefix + "/ARM_STATE", &TestController::on_state, this);
    lcm.subscribe(prefix + "/REFUSAL", &TestController::on_refusal, this);
  }

  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto* b = static_cast<const std::uint8_t*>(rbuf->data);
    const auto s = messages::decode<arm_state_t>(rbuf->data, static_cast<int>(rbuf->data_size));
    ASSERT_TRUE(s.has_value());
    // A lockstep re-send repeats the previous state exactly; keep only new ones.
    if (!states.empty() && s->seq == states.back().seq) {
      EXPECT_EQ(std::vector<std::uint8_t>(b, b + rbuf->data_size), state_bytes.back());
      return;
    }
    state_bytes.emplace_back(b, b + rbuf->data_size);
    states.push_back(*s);
    if (script) script(*s);
  }

  void on_refusal(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto r = messages::decode<refusal_t>(rbuf->data, static_cast<int>(rbuf->data_size));
    ASSERT_TRUE(r.has_value());
    refusals.push_back(*r);
  }

  // Gravity-compensated PD towards q_goal, from the state it answers; gains per joint for the
  // planar_2link's inertias (about 4 rad/s, damping ratio 1 on joint 1; 24 rad/s on joint 2).
  Eigen::VectorXd pd(const arm_state_t& s, const Eigen::VectorXd& q_goal) {
    const Eigen::Map<const Eigen::VectorXd> q(s.q.data(), s.num_joints),
        qd(s.qd.data(), s.num_joints);
    const Eigen::Vector2d kp(6.0, 10.0), kd(3.0, 0.8);
    return model::gravity(robot.model, data, q) + kp.cwiseProduct(q_goal - q) - kd.cwiseProduct(qd);
  }

  arm_command_t command(const arm_state_t& s, const Eigen::VectorXd& tau, bool armed = true) {
    return testing::torque_command(s, tau, kController, ++seq, armed, "pd");
  }

  void send(const arm_command_t& c) { lcm.publish(prefix + "/ARM_COMMAND", &c); }
  void send_raw(const std::vector<std::uint8_t>& bytes) {
    lcm.publish(prefix + "/ARM_COMMAND", bytes.data(), static_cast<unsigned int>(bytes.size()));
  }
  void sim(std::int32_t action, std::int64_t request, std::int32_t steps = 0,
           std::vector<double> q = {}, std::vector<double> qd = {}, double payload_mass = 0.0,
           const Eigen::Vector3d& payload_com = Eigen::Vector3d::Zero()) {
    sim_control_t m{};
    m.utime = 0;
    m.sender_id = 99;
    m.seq = request;
    m.request_id = request;
    m.action = action;
    m.step_count = steps;
    m.num_joints = static_cast<std::int32_t>(q.size());
    m.q = std::move(q);
    m.qd = std::move(qd);
    m.payload_mass = payload_mass;
    for (int k = 0; k < 3; ++k) m.payload_com[k] = payload_com[k];
    lcm.publish(prefix + "/SIM_CONTROL", &m);
  }
};

// memq delivers on the next handle(); the node's run() returns right after publishing its last
// state, so hand what is still queued to the controller (without answering any more).
void deliver_rest(lcm::LCM& lcm, TestController& ctrl) {
  ctrl.script = nullptr;
  while (lcm.handleTimeout(0) > 0) {
  }
}

PlantNodeOptions lockstep_options(double duration) {
  PlantNodeOptions o;
  o.prefix = "arm1";
  o.clock = ClockMode::kLockstep;
  o.duration = duration;
  o.sender_id = kPlantSession;
  o.resend_interval = 1.0;  // memq does not lose messages; a re-send here would be a bug
  o.log_refusals = false;
  return o;
}

std::vector<std::vector<std::uint8_t>> lockstep_run(const Eigen::VectorXd& goal) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  PlantNode node(lcm, robot, plant_options(), lockstep_options(0.5));
  TestController ctrl(lcm, "arm1", robot);
  ctrl.script = [&](const arm_state_t& s) { ctrl.send(ctrl.command(s, ctrl.pd(s, goal))); };
  EXPECT_EQ(node.run(), 0);
  deliver_rest(lcm, ctrl);
  EXPECT_EQ(node.summary().state_resends, 0);
  return ctrl.state_bytes;
}

TEST(PlantNodeMemq, LockstepIsBitForBitRepeatable) {
  const Eigen::Vector2d goal(1.0, -0.5);
  const auto a = lockstep_run(goal);
  const auto b = lockstep_run(goal);
  ASSERT_EQ(a.size(), 501u);  // state 0 plus one per step of 0.5 s at 1 ms
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k], b[k]) << "state " << k
                          << " differs between two runs of the same command sequence";
  }
  // The run actually moved (a test that compares two frozen arms would prove nothing).
  const auto last =
      messages::decode<arm_state_t>(a.back().data(), static_cast<int>(a.back().size()));
  ASSERT_TRUE(last);
  EXPECT_GT(std::abs(last->q[0]), 0.1);
}

TEST(PlantNodeMemq, LockstepStateFieldsAreFilled) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  PlantNode node(lcm, robot, plant_options(), lockstep_options(0.01));
  TestController ctrl(lcm, "arm1", robot);
  ctrl.script = [&](const arm_state_t& s) {
    ctrl.send(ctrl.command(s, ctrl.pd(s, Eigen::Vector2d(0.2, 0.1))));
  };
  ASSERT_EQ(node.run(), 0);
  deliver_rest(lcm, ctrl);
  ASSERT_EQ(ctrl.states.size(), 11u);
  const arm_state_t& s0 = ctrl.states[0];
  EXPECT_EQ(s0.seq, 0);
  EXPECT_EQ(s0.sender_id, kPlantSession);
  EXPECT_EQ(s0.step_count, 0);
  EXPECT_EQ(s0.last_command_seq, -1);
  EXPECT_EQ(s0.applied_mode, 0);
  EXPECT_EQ(s0.arm_flags, int{arm_state_t::ARM_FLAG_LOCKSTEP} |
                              int{arm_state_t::ARM_FLAG_NO_COMMAND} |
                              int{arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK});
  for (std::size_t k = 1; k < ctrl.states.size(); ++k) {
    const arm_state_t& s = ctrl.states[k];
    EXPECT_EQ(s.seq, static_cast<std::int64_t>(k));
    EXPECT_EQ(s.step_count, static_cast<std::int64_t>(k));
    EXPECT_EQ(s.sim_utime, static_cast<std::int64_t>(k) * 1000);
    EXPECT_EQ(s.utime, s.sim_utime);  // lockstep stamps sim time
    EXPECT_EQ(s.last_command_seq, static_cast<std::int64_t>(k) - 1);
    EXPECT_EQ(s.last_command_sender_id, kController);
    EXPECT_EQ(s.applied_mode, arm_command_t::MODE_TORQUE);
    EXPECT_EQ(s.arm_flags, arm_state_t::ARM_FLAG_LOCKSTEP);
    EXPECT_EQ(s.num_commands_applied, static_cast<std::int64_t>(k));
    EXPECT_EQ(s.num_commands_refused, 0);
    EXPECT_EQ(s.num_watchdog_trips, 0);
    ASSERT_EQ(s.num_joints, 2);
    EXPECT_EQ(s.joint_names, (std::vector<std::string>{"joint1", "joint2"}));
    for (const auto* v : {&s.q, &s.qd, &s.motor_q, &s.motor_qd, &s.tau_measured, &s.tau_applied,
                          &s.voltage_applied, &s.motor_current}) {
      ASSERT_EQ(v->size(), 2u);
      for (double x : *v) EXPECT_TRUE(std::isfinite(x));
    }
    EXPECT_EQ(s.joint_flags.size(), 2u);
  }
  const PlantNodeSummary sum = node.summary();
  EXPECT_EQ(sum.steps, 10);
  EXPECT_EQ(sum.commands_applied, 10);  // the answer to the last state comes after the run ended
  EXPECT_NE(node.summary_line().find("10 steps"), std::string::npos) << node.summary_line();
}

TEST(PlantNodeMemq, BadCommandsAreRefusedCountedAnnouncedAndThePlantKeepsStepping) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  PlantNode node(lcm, robot, plant_options(), lockstep_options(0.03));
  TestController ctrl(lcm, "arm1", robot);
  const Eigen::Vector2d goal(0.1, 0.1);

  // Before the plant's first state: the start guard.
  arm_state_t none;
  none.seq = 0;
  none.sender_id = kPlantSession;
  none.utime = 0;
  ctrl.send(ctrl.command(none, Eigen::Vector2d::Zero()));

  std::vector<int> expected;  // reason codes, in order
  expected.push_back(refusal_t::REASON_NOT_ALLOWED);
  std::int64_t stale_seq = -1;
  ctrl.script = [&](const arm_state_t& s) {
    const Eigen::VectorXd tau = ctrl.pd(s, goal);
    switch (s.seq) {
      case 3: {  // NaN
        arm_command_t c = ctrl.command(s, tau);
        c.value[1] = kNaN;
        ctrl.send(c);
        expected.push_back(refusal_t::REASON_NOT_FINITE);
        break;
      }
      case 5: {  // wrong joint count
        ctrl.send(ctrl.command(s, Eigen::Vector3d(0.0, 0.0, 0.0)));
        expected.push_back(refusal_t::REASON_SIZE_MISMATCH);
        break;
      }
      case 7: {  // stale seq: an old seq again, answering this state
        arm_command_t c = ctrl.command(s, tau);
        c.seq = stale_seq;
        ctrl.send(c);
        expected.push_back(refusal_t::REASON_STALE);
        break;
      }
      case 9: {  // for another plant session
        arm_command_t c = ctrl.command(s, tau);
        c.state_sender_id = kPlantSession + 1;
        ctrl.send(c);
        expected.push_back(refusal_t::REASON_FOREIGN_SESSION);
        break;
      }
      case 11: {  // a second controller session while this one holds the plant
        arm_command_t c = ctrl.command(s, tau);
        c.sender_id = kController + 1;
        c.seq = 0;
        ctrl.send(c);
        expected.push_back(refusal_t::REASON_FOREIGN_SESSION);
        break;
      }
      case 13: {  // garbage bytes, then a short buffer claiming 100 million joints
        ctrl.send_raw({1, 2, 3, 4, 5});
        arm_command_t c = ctrl.command(s, tau);
        std::vector<std::uint8_t> bytes(static_cast<std::size_t>(c.getEncodedSize()));
        c.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
        // num_joints precedes the 2 values, which precede mac_length (0, no tag bytes)
        const std::size_t count_at = bytes.size() - 4 - 8 * 2 - 4;
        const std::uint32_t huge = 100000000;
        for (int k = 0; k < 4; ++k)
          bytes[count_at + static_cast<std::size_t>(k)] =
              static_cast<std::uint8_t>(huge >> (24 - 8 * k));
        ctrl.send_raw(bytes);
        expected.push_back(refusal_t::REASON_DECODE_FAILED);
        expected.push_back(refusal_t::REASON_DECODE_FAILED);
        break;
      }
      case 15: {  // a second answer to the same state
        ctrl.send(ctrl.command(s, tau));
        expected.push_back(refusal_t::REASON_STALE);
        break;
      }
      default:
        break;
    }
    if (s.seq == 2) stale_seq = ctrl.seq + 1;  // the seq of the answer to state 2
    ctrl.send(ctrl.command(s, tau));           // the good answer
  };
  ASSERT_EQ(node.run(), 0);
  deliver_rest(lcm, ctrl);

  // The plant kept stepping through all of it.
  ASSERT_EQ(ctrl.states.size(), 31u);
  EXPECT_EQ(ctrl.states.back().step_count, 30);
  ASSERT_EQ(ctrl.refusals.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const refusal_t& r = ctrl.refusals[k];
    EXPECT_EQ(r.reason_code, expected[k]) << "refusal " << k << ": " << r.reason;
    EXPECT_EQ(r.channel, "arm1/ARM_COMMAND");
    EXPECT_EQ(r.type_name, "arm_command_t");
    EXPECT_EQ(r.node_name, "arm-plant");
    EXPECT_EQ(r.sender_id, kPlantSession);
    EXPECT_EQ(r.seq, static_cast<std::int64_t>(k));
    EXPECT_EQ(r.num_refused, static_cast<std::int64_t>(k) + 1);
    EXPECT_FALSE(r.reason.empty());
  }
  EXPECT_EQ(ctrl.refusals[1].field, "value[1]");
  EXPECT_EQ(ctrl.refusals[6].offending_sender_id, 0);  // undecodable: unknown sender
  EXPECT_EQ(ctrl.refusals[6].offending_seq, -1);
  EXPECT_NE(ctrl.refusals[7].reason.find("100000000"), std::string::npos)
      << ctrl.refusals[7].reason;

  // Counted in the states, and flagged in the state after each refusal.
  const auto n_expected = static_cast<std::int64_t>(expected.size());
  EXPECT_EQ(ctrl.states.back().num_commands_refused, n_expected);
  EXPECT_EQ(ctrl.states[0].num_commands_refused, 1);  // the start-guard refusal
  EXPECT_TRUE(ctrl.states[0].arm_flags & arm_state_t::ARM_FLAG_INVALID_COMMAND);
  // The second answer to state 15 arrives after the plant stepped on the first one and published
  // state 16, so it is flagged in state 17.
  for (int seq : {4, 6, 8, 10, 12, 14, 17}) {
    EXPECT_TRUE(ctrl.states[static_cast<std::size_t>(seq)].arm_flags &
                arm_state_t::ARM_FLAG_INVALID_COMMAND)
        << "state " << seq;
  }
  for (int seq : {1, 2, 3, 5, 16, 18, 30}) {
    EXPECT_FALSE(ctrl.states[static_cast<std::size_t>(seq)].arm_flags &
                 arm_state_t::ARM_FLAG_INVALID_COMMAND)
        << "state " << seq;
  }
  // Every state answered by a good command was applied.
  EXPECT_EQ(ctrl.states.back().num_commands_applied, 30);
  EXPECT_EQ(node.summary().commands_refused, n_expected);
}

struct PayloadRecorder {
  std::vector<arm_msgs::plant_payload_t> all;
  std::vector<std::int64_t> after_states;  // states the test controller had seen by then
  const TestController* ctrl = nullptr;
  void on(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto m =
        messages::decode<arm_msgs::plant_payload_t>(rbuf->data, static_cast<int>(rbuf->data_size));
    ASSERT_TRUE(m.has_value());
    all.push_back(*m);
    after_states.push_back(static_cast<std::int64_t>(ctrl->states.size()));
  }
};

// A payload from the scenario schedule (at 0.05 s) and one over SIM_CONTROL (at state 100) are
// applied and announced on PLANT_PAYLOAD before the state they first act on; bad ones are refused
// naming the field, and change nothing. The physics of the change is plant_dynamics_test's; here
// the node's part: the plant's model holds the payload in force.
TEST(PlantNodeMemq, PayloadsAreAppliedAnnouncedAndBadOnesRefused) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  PlantNodeOptions options = lockstep_options(0.35);
  options.payloads.push_back({Eigen::Vector3d(0.05, 0.0, 0.0), 0.05, 0.3, "test: events[0]"});
  options.payload_resend_period = 0.1;
  PlantNode node(lcm, robot, plant_options(), options);
  TestController ctrl(lcm, "arm1", robot);
  PayloadRecorder payloads;
  payloads.ctrl = &ctrl;
  lcm.subscribe("arm1/PLANT_PAYLOAD", &PayloadRecorder::on, &payloads);
  const Eigen::Vector2d goal(0.3, 0.2);
  std::int64_t request = 0;
  ctrl.script = [&](const arm_state_t& s) {
    if (s.seq == 100) {
      ctrl.sim(sim_control_t::ACTION_SET_PAYLOAD, ++request, 0, {}, {}, -0.1);  // negative
      ctrl.sim(sim_control_t::ACTION_SET_PAYLOAD, ++request, 0, {}, {}, kNaN);  // not finite
      ctrl.sim(sim_control_t::ACTION_SET_PAYLOAD, ++request, 0, {}, {}, 0.5,
               Eigen::Vector3d(0.0, 3.0, 0.0));                                // 3 m away
      ctrl.sim(sim_control_t::ACTION_SET_PAYLOAD, ++request, 0, {}, {}, 1e6);  // too heavy
      ctrl.sim(sim_control_t::ACTION_SET_PAYLOAD, ++request, 0, {}, {}, 0.7,
               Eigen::Vector3d(0.1, 0.0, 0.02));  // good
    }
    ctrl.send(ctrl.command(s, ctrl.pd(s, goal)));
  };
  ASSERT_EQ(node.run(), 0);
  deliver_rest(lcm, ctrl);

  ASSERT_EQ(ctrl.refusals.size(), 4u);
  const std::vector<std::string> fields = {"payload_mass", "payload_mass", "payload_com",
                                           "payload_mass"};
  const std::vector<int> codes = {refusal_t::REASON_OUT_OF_RANGE, refusal_t::REASON_NOT_FINITE,
                                  refusal_t::REASON_OUT_OF_RANGE, refusal_t::REASON_OUT_OF_RANGE};
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(ctrl.refusals[k].field, fields[k]) << ctrl.refusals[k].reason;
    EXPECT_EQ(ctrl.refusals[k].reason_code, codes[k]) << ctrl.refusals[k].reason;
  }
  EXPECT_EQ(node.plant().payload().mass, 0.7);
  EXPECT_EQ(node.plant().payload().com, Eigen::Vector3d(0.1, 0.0, 0.02));
  EXPECT_NEAR(node.plant().model().bodies.back().inertial.mass,
              robot.model.bodies.back().inertial.mass + 0.7, 1e-12);
  EXPECT_EQ(node.summary().payload_changes, 2);

  // Announcements: none (0 kg) with state 0, 0.3 kg with the state at 0.051 s (the first step
  // from t >= 0.05 s), 0.7 kg with state 101, and re-sends every 0.1 s of sim time in between.
  ASSERT_GE(payloads.all.size(), 4u);
  EXPECT_EQ(payloads.all[0].mass, 0.0);
  EXPECT_EQ(payloads.after_states[0], 0);
  std::vector<double> masses;
  for (std::size_t k = 0; k < payloads.all.size(); ++k) {
    const auto& p = payloads.all[k];
    EXPECT_EQ(p.seq, static_cast<std::int64_t>(k));
    EXPECT_EQ(p.body, robot.model.bodies.back().name);
    if (masses.empty() || masses.back() != p.mass) {
      masses.push_back(p.mass);
      if (p.mass == 0.3) {
        EXPECT_EQ(p.sim_utime, 50000);
        EXPECT_EQ(p.request_id, 0);
        EXPECT_EQ(payloads.after_states[k], 51);  // announced before state 51 (t = 0.051 s)
      }
      if (p.mass == 0.7) {
        EXPECT_EQ(p.request_id, request);
        EXPECT_EQ(p.request_sender_id, 99);
        EXPECT_EQ(p.com[0], 0.1);
        EXPECT_EQ(payloads.after_states[k], 101);
      }
    }
  }
  EXPECT_EQ(masses, (std::vector<double>{0.0, 0.3, 0.7}));
  // unchanged since 0.101 s: re-sent at 0.201 and 0.301 s (every 0.1 s of sim time)
  EXPECT_EQ(std::count_if(payloads.all.begin(), payloads.all.end(),
                          [](const auto& m) { return m.mass == 0.7; }),
            3);
}

// A task objective for the 2-link arm (goal at the tool's place, one endpoint term) with
// `obstacles`, as the planner or armctl publishes it on <prefix>/ARM_OBJECTIVE.
arm_msgs::task_objective_t objective_message(const model::Model& m, std::int64_t sender,
                                             std::int64_t seq, std::int64_t id,
                                             const std::vector<task::Obstacle>& obstacles) {
  task::Objective o;
  o.id = id;
  o.version = 0;
  o.goal_kind = task::GoalKind::kTaskPosition;
  model::Data d(m);
  o.goal_position = model::end_effector_pose(m, d, Eigen::Vector2d::Zero()).translation();
  o.tool = task::tool_point(m, "", Eigen::Vector3d::Zero());
  o.terms.push_back({task::TermKind::kEndpointQuadratic, task::Space::kTask, "goal", 1.0, {}});
  o.obstacles = obstacles;
  arm_msgs::task_objective_t msg;
  msg.utime = 0;
  msg.sender_id = sender;
  msg.seq = seq;
  planner::wire::objective_to_message(o, "", Eigen::Vector3d::Zero(), msg);
  return msg;
}

// A sphere of 4 cm beside link 2's collision box at q = 0, 1 mm into its +y face (the box, 4 cm
// square, lies 0.07 m along the joint axis from the tool point, beside link 1; its middle is
// 0.12 m above the tool point), where the plant's fallback holds the arm when no controller
// commands it.
task::Obstacle sphere_at_tool(const model::Model& m, int id) {
  task::Obstacle o;
  o.id = id;
  o.name = "ball";
  o.shape = task::Obstacle::Shape::kSphere;
  model::Data d(m);
  o.pose.translation() = model::end_effector_pose(m, d, Eigen::Vector2d::Zero()).translation() +
                         Eigen::Vector3d(0.07, 0.02 + 0.04 - 0.001, 0.12);
  o.dims = Eigen::Vector3d(0.04, 0.0, 0.0);
  return o;
}

// Realtime: the arm rests in the plant's fallback; an objective with a sphere round link 2's
// end makes the plant's states report contacts on it, a later objective without it ends them.
// Before it, bad objectives are refused and counted on <prefix>/REFUSAL: one that does not
// decode, one whose obstacle count does not fit its bytes, sender_id 0, a sphere of radius 0,
// and one with more obstacles than the plant's world holds. No timing bound: the states are
// told apart by what the plant had handled when it published them (memq delivers in order, so
// a state published after the objective was handled carries its obstacles).
TEST(PlantNodeMemq, RealtimeObjectivesOnTheBusChangeTheContactsInTheStates) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  PlantNodeOptions options = lockstep_options(0.0);
  options.clock = ClockMode::kRealtime;
  PlantNode node(lcm, robot, plant_options(), options);
  TestController ctrl(lcm, "arm1", robot);
  const std::string channel = "arm1/ARM_OBJECTIVE";
  constexpr std::int64_t kPlanner = 555;
  std::int64_t seq = -1;
  auto publish = [&](const arm_msgs::task_objective_t& m) { lcm.publish(channel, &m); };
  std::int64_t with_ball_from = -1, without_from = -1;  // first state after each was handled
  std::int64_t ball_states = 0;
  bool touched_after_removal = false;
  ctrl.script = [&](const arm_state_t& s) {
    const bool ball = std::any_of(s.contacts.begin(), s.contacts.end(), [](const auto& c) {
      return c.other_kind == arm_msgs::contact_t::OTHER_OBSTACLE && c.other == 9;
    });
    ball_states += ball ? 1 : 0;
    if (without_from >= 0 && ball) touched_after_removal = true;
    if (s.seq == 20) {
      const std::uint8_t junk[] = {1, 2, 3};
      lcm.publish(channel, junk, sizeof junk);  // does not decode
      arm_msgs::task_objective_t m =
          objective_message(robot.model, kPlanner, ++seq, 1, {sphere_at_tool(robot.model, 9)});
      std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
      m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
      bytes.resize(bytes.size() / 2);  // the obstacle count claims more than the bytes hold
      lcm.publish(channel, bytes.data(), static_cast<unsigned int>(bytes.size()));
      m.sender_id = 0;
      publish(m);
      task::Obstacle flat = sphere_at_tool(robot.model, 9);
      flat.dims.x() = 0.0;
      publish(objective_message(robot.model, kPlanner, ++seq, 2, {flat}));
      std::vector<task::Obstacle> many;
      for (int k = 0; k <= kMaxContactObstacles; ++k) {
        task::Obstacle o = sphere_at_tool(robot.model, 100 + k);
        o.pose.translation().x() = 1.0 + 0.1 * k;  // far away: only the count is wrong
        many.push_back(o);
      }
      publish(objective_message(robot.model, kPlanner, ++seq, 3, many));
    }
    if (s.seq == 40)
      publish(objective_message(robot.model, kPlanner, ++seq, 4, {sphere_at_tool(robot.model, 9)}));
    if (with_ball_from < 0 && node.plant().obstacles().size() == 1) with_ball_from = s.seq + 1;
    if (with_ball_from >= 0 && s.seq == with_ball_from + 50) {
      publish(objective_message(robot.model, kPlanner, ++seq, 4,
                                {sphere_at_tool(robot.model, 9)}));  // a re-send: ignored
      publish(objective_message(robot.model, kPlanner, ++seq, 5, {}));
    }
    if (without_from < 0 && with_ball_from >= 0 && node.plant().obstacles().empty())
      without_from = s.seq + 1;
    if (without_from >= 0 && s.seq >= without_from + 100) node.request_stop();
  };
  ASSERT_EQ(node.run(), 0);
  deliver_rest(lcm, ctrl);

  ASSERT_GE(with_ball_from, 0) << "the objective with the sphere was taken";
  ASSERT_GE(without_from, 0) << "and the one without it";
  EXPECT_GT(ball_states, 0) << "states between the two report contacts on the sphere (id 9)";
  EXPECT_FALSE(touched_after_removal) << "none after the sphere was removed";
  for (const arm_state_t& s : ctrl.states) {
    const bool ball = std::any_of(s.contacts.begin(), s.contacts.end(), [](const auto& c) {
      return c.other_kind == arm_msgs::contact_t::OTHER_OBSTACLE && c.other == 9;
    });
    if (s.seq <= 40) {
      EXPECT_FALSE(ball) << "state " << s.seq << ", before the objective";
    }
  }
  std::vector<refusal_t> refused;
  for (const refusal_t& r : ctrl.refusals) {
    if (r.channel == channel) refused.push_back(r);
  }
  ASSERT_EQ(refused.size(), 5u);
  const std::vector<int> codes = {refusal_t::REASON_DECODE_FAILED, refusal_t::REASON_DECODE_FAILED,
                                  refusal_t::REASON_OUT_OF_RANGE, refusal_t::REASON_OUT_OF_RANGE,
                                  refusal_t::REASON_OUT_OF_RANGE};
  for (std::size_t k = 0; k < refused.size(); ++k) {
    EXPECT_EQ(refused[k].reason_code, codes[k]) << refused[k].field << ": " << refused[k].reason;
    EXPECT_EQ(refused[k].type_name, "task_objective_t");
    EXPECT_EQ(refused[k].num_refused, static_cast<std::int64_t>(k + 1));
  }
  EXPECT_EQ(refused[2].field, "sender_id");
  EXPECT_EQ(refused[4].field, "num_obstacles");
  const PlantNodeSummary sum = node.summary();
  EXPECT_EQ(sum.objectives_refused, 5);
  EXPECT_EQ(sum.objectives_applied, 2);
  EXPECT_EQ(sum.obstacle_changes, 2);
  EXPECT_EQ(sum.commands_refused, 0) << "objective refusals are not command refusals";
}

// Lockstep: a valid objective on the bus with new obstacles is not taken (counted as ignored),
// so the states are those of a run without it, byte for byte.
TEST(PlantNodeMemq, LockstepIgnoresObjectivesFromTheBusAndStaysBitIdentical) {
  const Eigen::Vector2d goal(1.0, -0.5);
  const auto baseline = lockstep_run(goal);
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  PlantNode node(lcm, robot, plant_options(), lockstep_options(0.5));
  TestController ctrl(lcm, "arm1", robot);
  ctrl.script = [&](const arm_state_t& s) {
    if (s.seq == 10) {
      const arm_msgs::task_objective_t m =
          objective_message(robot.model, 555, 0, 1, {sphere_at_tool(robot.model, 9)});
      lcm.publish("arm1/ARM_OBJECTIVE", &m);
    }
    ctrl.send(ctrl.command(s, ctrl.pd(s, goal)));
  };
  ASSERT_EQ(node.run(), 0);
  deliver_rest(lcm, ctrl);
  EXPECT_EQ(node.summary().objectives_ignored, 1);
  EXPECT_TRUE(node.plant().obstacles().empty());
  EXPECT_EQ(ctrl.state_bytes, baseline);
}

TEST(PlantNodeMemq, RealtimeWatchdogEngagesWithinTheTimeoutHoldsTheArmAndNeedsAReArm) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  PlantNodeOptions o;
  o.prefix = "arm1";
  o.clock = ClockMode::kRealtime;
  o.duration = 1.2;           // [s] sim = wall in realtime
  o.watchdog_timeout = 0.05;  // [s]
  o.sender_id = kPlantSession;
  o.log_refusals = false;
  o.max_command_age = 0.0;  // the re-arm rule alone (the age rule would refuse the 0.4 s old
                            // command below first, as late)
  PlantNode node(lcm, robot, plant_options(), o);
  TestController ctrl(lcm, "arm1", robot);
  const Eigen::Vector2d goal(0.5, -0.4);
  // Commanded until sim time 0.4 s (arm still moving towards the goal), silent until 0.8 s,
  // then answering again: first with a command computed from the last state seen before the
  // silence (must be refused: it does not answer a fallback state), then normally.
  std::optional<arm_state_t> last_before_silence;
  bool resumed = false;
  ctrl.script = [&](const arm_state_t& s) {
    if (s.sim_utime < 400000) {
      ctrl.send(ctrl.command(s, ctrl.pd(s, goal)));
      last_before_silence = s;
    } else if (s.sim_utime >= 800000) {
      if (!resumed) {
        resumed = true;
        ctrl.send(ctrl.command(*last_before_silence, ctrl.pd(s, goal)));
      }
      ctrl.send(ctrl.command(s, ctrl.pd(s, goal)));
    }
  };
  ASSERT_EQ(node.run(), 0);
  deliver_rest(lcm, ctrl);
  const auto& st = ctrl.states;
  ASSERT_GT(st.size(), 1000u);

  // The last state of the commanded phase, and the first state with the fallback flag after it.
  std::size_t first_fb = 0, last_cmd = 0;
  for (std::size_t k = 1; k < st.size(); ++k) {
    if (st[k].sim_utime < 400000) last_cmd = k;
  }
  for (std::size_t k = last_cmd + 1; k < st.size() && first_fb == 0; ++k) {
    if (st[k].arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK) first_fb = k;
  }
  ASSERT_GT(first_fb, 0u) << "the fallback never engaged in the silence";
  // A machine that stalls this process past the timeout while commands still come trips the
  // watchdog early, and the next command re-arms it (this test is about the silence, not about
  // scheduling): allowed, as long as the arm was under control when the silence began; the
  // silence then adds exactly one trip.
  EXPECT_FALSE(st[last_cmd].arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK)
      << "the fallback held when the silence began";
  EXPECT_FALSE(st[first_fb].arm_flags & arm_state_t::ARM_FLAG_DISARMED);
  EXPECT_EQ(st[first_fb].num_watchdog_trips, st[last_cmd].num_watchdog_trips + 1);
  // Within the timeout, on the plant's own clock (the states' utime: wall time in realtime)
  // from the last answered state to the flagged one: at least the timeout (less 2 ms of the
  // clocks' rounding), at most the timeout plus 5 ms (the 1 ms check tick and the reply) plus
  // twice the longest interval between two states in the window (the tick that trips and the
  // state that shows it: a plant that is not scheduled cannot step, so a stall of the machine
  // widens the bound by what it took; quiet, that interval is the 1 ms step).
  double longest_gap = 0.0;
  for (std::size_t k = last_cmd + 1; k <= first_fb; ++k) {
    longest_gap = std::max(longest_gap, static_cast<double>(st[k].utime - st[k - 1].utime) * 1e-6);
  }
  const double latency = static_cast<double>(st[first_fb].utime - st[last_cmd].utime) * 1e-6;
  std::cout << "fallback after " << latency << " s of silence (longest interval between states "
            << longest_gap << " s)\n";
  EXPECT_GE(latency, 0.05 - 0.002) << "tripped before the timeout";
  EXPECT_LE(latency, 0.05 + 0.005 + 2.0 * longest_gap);

  // Holds: from the engagement until the controller resumes, q stays where the fallback engaged.
  // Gravity is cancelled exactly (the fallback's k(q) uses the plant's own model), so the only
  // motion is the stop of the arm that was still moving: with the damping kd alone (kp and the
  // joint friction only shorten it) joint 1 travels at most |qd0| M11 / kd = 0.2 * 0.36 / 3 =
  // 0.024 rad for |qd0| <= 0.2 rad/s, asserted here; 0.03 rad adds margin for the coupling to
  // joint 2. An arm that fell under gravity would leave this band within 0.1 s.
  ASSERT_LT(std::abs(st[first_fb].qd[0]) + std::abs(st[first_fb].qd[1]), 0.2);
  EXPECT_GT(std::abs(st[last_cmd].qd[0]), 0.05)
      << "the arm should still be moving when commands stop";
  const Eigen::Vector2d q_hold(st[first_fb].q[0], st[first_fb].q[1]);
  double worst = 0.0;
  std::size_t end_hold = first_fb;
  for (std::size_t k = first_fb; k < st.size() && st[k].sim_utime < 800000; ++k) {
    worst = std::max(worst, (Eigen::Vector2d(st[k].q[0], st[k].q[1]) - q_hold).norm());
    EXPECT_TRUE(st[k].arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK) << "state " << k;
    end_hold = k;
  }
  EXPECT_LT(worst, 0.03);
  EXPECT_LT(std::abs(st[end_hold].qd[0]) + std::abs(st[end_hold].qd[1]), 1e-2)
      << "the arm is not at rest";
  EXPECT_GT(end_hold - first_fb, 300u);  // the hold was observed for most of the 0.4 s silence

  // Re-arm: the command computed from a pre-fallback state was refused, the next one re-armed.
  ASSERT_FALSE(ctrl.refusals.empty());
  EXPECT_EQ(ctrl.refusals.front().reason_code, refusal_t::REASON_NOT_ALLOWED)
      << ctrl.refusals.front().reason;
  EXPECT_EQ(ctrl.refusals.front().field, "armed");
  EXPECT_FALSE(st.back().arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK);
  // The silence trips once. A later trip can only come from this test's controller thread going
  // unscheduled for 50 ms on a busy machine (this test is about the trip and the re-arm, not
  // about scheduling): accepted when the arm was re-armed after it, which the last state's flags
  // show, and when the commanded share stays above 700 of the run's ~800 commands.
  EXPECT_GE(st.back().num_watchdog_trips, 1);
  EXPECT_GT(st.back().num_commands_applied, 700);
  // Realtime stamps wall time (microseconds since the epoch), sim time runs separately.
  EXPECT_GT(st.back().utime, 1'600'000'000'000'000);
  EXPECT_EQ(st.back().sim_utime, st.back().step_count * 1000);
}

TEST(PlantNodeMemq, AbsurdFiniteTorquesNeverGiveANonFiniteState) {
  // Nothing clips 1e300 N m here (no motors, no saturation). Bullet clamps coordinate velocities
  // (1e9 rad/s), so the physics stays finite and the node runs on; if it ever did not, the node
  // must stop with code 3 without publishing the bad state. Either way no published number is
  // non-finite.
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  PlantOptions po = plant_options();
  po.motors = false;
  po.saturation = false;
  PlantNode node(lcm, robot, po, lockstep_options(0.2));
  TestController ctrl(lcm, "arm1", robot);
  ctrl.script = [&](const arm_state_t& s) {
    ctrl.send(ctrl.command(s, Eigen::Vector2d(1e300, -1e300)));
  };
  const int rc = node.run();
  deliver_rest(lcm, ctrl);
  EXPECT_TRUE(rc == 0 || rc == 3) << rc;
  for (const auto& s : ctrl.states) {
    for (const auto* v : {&s.q, &s.qd, &s.tau_measured, &s.tau_applied}) {
      for (double x : *v) ASSERT_TRUE(std::isfinite(x)) << "state " << s.seq;
    }
  }
}

TEST(PlantNodeMemq, TheNonFiniteGuardNamesTheFirstBadEntry) {
  Measurement m;
  for (Eigen::VectorXd* v : {&m.q, &m.qd, &m.motor_q, &m.motor_qd, &m.tau_measured, &m.tau_applied,
                             &m.voltage_applied, &m.current}) {
    *v = Eigen::VectorXd::Zero(2);
  }
  EXPECT_EQ(describe_non_finite(m, true), "");
  m.current[1] = kNaN;
  EXPECT_EQ(describe_non_finite(m, true), "motor_current[1] = nan");
  EXPECT_EQ(describe_non_finite(m, false), "");  // no motor layer: motor side is NaN by contract
  m.qd[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(describe_non_finite(m, false), "qd[0] = inf");
}

std::vector<std::uint8_t> encoded(const arm_command_t& c) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(c.getEncodedSize()));
  c.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

// The replay attack on a fixed session id: a plant restarted with the same sender_id is fed the
// commands a dead controller sent to its previous start, each when the state it answered (same
// seq) comes round again, so every rule but the start's nonce is satisfied. None is applied,
// every one is refused as FOREIGN_SESSION on state_nonce and counted, and the arm stays where
// the fallback holds it. Realtime (a random nonce per start even with a fixed id); counts are
// exact (memq loses nothing) and nothing is timed.
TEST(PlantNodeMemq, ARestartedPlantWithTheSameSenderIdAppliesNoneOfTheLoggedCommands) {
  const auto robot = two_link();
  PlantNodeOptions o;
  o.prefix = "arm1";
  o.clock = ClockMode::kRealtime;
  o.duration = 0.3;  // [s] 300 steps, a state per step
  o.sender_id = kPlantSession;
  o.log_refusals = false;
  o.max_command_age = 0.0;  // only the rule under test may refuse (the replay is prompt anyway)
  const std::int64_t last_step = 300;  // the run ends on that state: its answer is never read
  const Eigen::Vector2d goal(0.5, -0.4);

  std::map<std::int64_t, std::vector<std::uint8_t>> logged;  // state seq -> its answer, encoded
  std::int64_t first_nonce = 0;
  {
    lcm::LCM lcm("memq://");
    PlantNode node(lcm, robot, plant_options(), o);
    TestController ctrl(lcm, "arm1", robot);
    ctrl.script = [&](const arm_state_t& s) {
      logged[s.seq] = encoded(ctrl.command(s, ctrl.pd(s, goal)));
      ctrl.send_raw(logged[s.seq]);
    };
    ASSERT_EQ(node.run(), 0);
    deliver_rest(lcm, ctrl);
    first_nonce = node.nonce();
    // The logged commands control the arm: most were applied and moved it (the PD pulls joint 1
    // 0.5 rad towards the goal; 0.05 rad in 0.3 s is far above the sensor noise of 1e-5 rad).
    ASSERT_GT(node.summary().commands_applied, 200);
    EXPECT_GT(std::abs(ctrl.states.back().q[0] - ctrl.states.front().q[0]), 0.05);
  }

  lcm::LCM lcm("memq://");
  PlantNode node(lcm, robot, plant_options(), o);
  EXPECT_EQ(node.session(), kPlantSession);
  EXPECT_NE(node.nonce(), first_nonce);
  EXPECT_NE(node.nonce(), 0);
  TestController replayer(lcm, "arm1", robot);
  std::int64_t sent = 0;
  replayer.script = [&](const arm_state_t& s) {
    EXPECT_EQ(s.session_nonce, node.nonce());
    const auto it = logged.find(s.seq);
    if (it == logged.end() || s.step_count >= last_step) return;
    replayer.send_raw(it->second);
    ++sent;
  };
  ASSERT_EQ(node.run(), 0);
  deliver_rest(lcm, replayer);
  ASSERT_GT(sent, 200);
  const PlantNodeSummary sum = node.summary();
  EXPECT_EQ(sum.commands_applied, 0);
  EXPECT_EQ(sum.commands_refused, sent);
  ASSERT_EQ(static_cast<std::int64_t>(replayer.refusals.size()), sent);
  for (const refusal_t& r : replayer.refusals) {
    EXPECT_EQ(r.reason_code, refusal_t::REASON_FOREIGN_SESSION) << r.reason;
    EXPECT_EQ(r.field, "state_nonce") << r.reason;
  }
  const arm_state_t& last = replayer.states.back();
  EXPECT_EQ(last.num_commands_applied, 0);
  EXPECT_TRUE(last.arm_flags & arm_state_t::ARM_FLAG_NO_COMMAND);
  // Held by the fallback at the start posture: gravity is cancelled exactly, so only the sensor
  // noise (1e-5 rad) moves q; 1e-3 rad is far below the 0.05 rad the replay moved it before.
  EXPECT_LT(std::abs(last.q[0] - replayer.states.front().q[0]), 1e-3);
}

// A lockstep plant with a fixed sender_id keeps a fixed nonce, so its states repeat byte for
// byte (LockstepIsBitForBitRepeatable); the nonce is a digest of the id and the start
// configuration, so another id or another start posture gives another one. Without a fixed id,
// and in realtime, every start draws a new one.
TEST(PlantNodeMemq, TheStartNonceIsFixedOnlyForLockstepWithAFixedSenderId) {
  const auto robot = two_link();
  auto nonce_of = [&](PlantNodeOptions o) {
    lcm::LCM lcm("memq://");
    return PlantNode(lcm, robot, plant_options(), o).nonce();
  };
  PlantNodeOptions o = lockstep_options(0.1);
  const std::int64_t fixed = nonce_of(o);
  EXPECT_NE(fixed, 0);
  EXPECT_EQ(nonce_of(o), fixed);
  PlantNodeOptions other_id = o;
  other_id.sender_id = kPlantSession + 1;
  EXPECT_NE(nonce_of(other_id), fixed);
  PlantNodeOptions other_posture = o;
  other_posture.initial_q = {0.1, 0.0};
  EXPECT_NE(nonce_of(other_posture), fixed);
  PlantNodeOptions random_id = o;
  random_id.sender_id = 0;
  EXPECT_NE(nonce_of(random_id), nonce_of(random_id));
  PlantNodeOptions realtime = o;
  realtime.clock = ClockMode::kRealtime;
  EXPECT_NE(nonce_of(realtime), nonce_of(realtime));
  EXPECT_NE(nonce_of(realtime), fixed);
}

// With authentication on, the nonce is inside the signed bytes: a command signed with the key
// but for another start (its state_nonce) is refused as FOREIGN_SESSION on state_nonce, and a
// signed command whose state_nonce was changed afterwards fails its tag (UNAUTHENTICATED).
// Neither is applied; the signed loop runs on. Lockstep, memq: exact counts.
TEST(PlantNodeMemq, SignedCommandsWithAnotherStartsNonceAreRefused) {
  const auto robot = two_link();
  messages::AuthKey key;
  key.bytes.fill(0x5a);
  PlantNodeOptions o = lockstep_options(0.05);
  o.auth_key = key;
  lcm::LCM lcm("memq://");
  PlantNode node(lcm, robot, plant_options(), o);
  TestController ctrl(lcm, "arm1", robot);
  const std::string channel = "arm1/ARM_COMMAND";
  std::int64_t rogue_seq = 0, wrong_nonce = 0, altered = 0;
  ctrl.script = [&](const arm_state_t& s) {
    const Eigen::VectorXd tau = ctrl.pd(s, Eigen::Vector2d(0.2, 0.1));
    if (s.seq % 5 == 2) {
      // signed by this controller's session, answering the pending state, but for another
      // start of this plant: without the nonce rule it would be the accepted answer
      arm_command_t other = ctrl.command(s, tau);
      other.state_nonce = s.session_nonce ^ 1;
      messages::sign(other, key, channel);
      ctrl.send(other);
      ++wrong_nonce;
      arm_command_t changed = ctrl.command(s, tau);  // signed, then its nonce changed
      changed.sender_id = kController + 2;
      changed.seq = ++rogue_seq;
      changed.state_nonce = s.session_nonce ^ 1;
      messages::sign(changed, key, channel);
      changed.state_nonce = s.session_nonce;
      ctrl.send(changed);
      ++altered;
    }
    arm_command_t c = ctrl.command(s, tau);
    messages::sign(c, key, channel);
    ctrl.send(c);
  };
  ASSERT_EQ(node.run(), 0);
  deliver_rest(lcm, ctrl);
  ASSERT_GT(wrong_nonce, 5);
  const PlantNodeSummary sum = node.summary();
  EXPECT_EQ(sum.commands_applied, 50);  // one signed answer per step of 0.05 s at 1 ms
  EXPECT_EQ(sum.commands_unauthenticated, altered);
  EXPECT_EQ(sum.commands_refused, wrong_nonce + altered);
  std::int64_t foreign = 0, unauthenticated = 0;
  for (const refusal_t& r : ctrl.refusals) {
    if (r.reason_code == refusal_t::REASON_FOREIGN_SESSION && r.field == "state_nonce") ++foreign;
    if (r.reason_code == refusal_t::REASON_UNAUTHENTICATED) ++unauthenticated;
  }
  EXPECT_EQ(foreign, wrong_nonce);
  EXPECT_EQ(unauthenticated, altered);
  // and nothing else: every genuine answer was the one applied (none found its state answered)
  EXPECT_EQ(static_cast<std::int64_t>(ctrl.refusals.size()), foreign + unauthenticated);
}

TEST(PlantNodeMemq, RefusesBadNodeOptionsWithAMessage) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  auto expect_invalid = [&](PlantNodeOptions o, const std::string& needle) {
    try {
      PlantNode node(lcm, robot, plant_options(), o);
      ADD_FAILURE() << "accepted options that should fail with '" << needle << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  PlantNodeOptions o;
  o.initial_q = {0.1};
  expect_invalid(o, "initial_q has 1 entries");  // named by where it came from
  o.initial_q_origin = "x.yaml: initial_q";
  expect_invalid(o, "x.yaml: initial_q has 1 entries");
  o.initial_q = {0.1, kNaN};
  expect_invalid(o, "not finite");
  o.initial_q = {};
  o.publish_rate = 5000.0;
  expect_invalid(o, "--rate 5000 Hz is above");
  o.publish_rate = 0.0;
  o.prefix = "bad prefix.*";
  expect_invalid(o, "channel prefix");
  o.prefix = "";
  o.watchdog_timeout = 0.0;
  expect_invalid(o, "--watchdog-timeout");
}

}  // namespace
}  // namespace arm::plant
