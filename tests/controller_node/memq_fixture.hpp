// What the controller-node tests on memq:// share: the rigid 2-link arm, node options, and an
// Observer that records the bus and publishes the test's own requests. Header-only (the tests
// are separate executables).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <thread>
#include <vector>

#include "arm/messages/decode.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/loaders.hpp"
#include "arm/model/parameters.hpp"
#include "arm/planner/objective_wire.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/reference_knot_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "controller_node.hpp"
#include "plant_node.hpp"
#include "two_link_state.hpp"

namespace arm::controller::memq_testing {

using arm_msgs::arm_command_t;
using arm_msgs::arm_state_t;
using arm_msgs::controller_select_t;
using arm_msgs::controller_status_t;
using arm_msgs::lyapunov_report_t;
using arm_msgs::reference_trajectory_t;
using arm_msgs::refusal_t;

inline constexpr std::int64_t kPlantSession = 4242;
inline constexpr std::int64_t kControllerSession = 5151;
inline constexpr std::int64_t kTool = 99;  // the test's own sender id (selects, references)
inline const char* const kPrefix = "arm1";

inline model::RobotDescription two_link() {
  return model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
}

inline plant::PlantOptions rigid() {
  plant::PlantOptions o;
  o.dt = 1e-3;
  o.motors = false;
  o.friction = false;
  o.saturation = false;
  o.joint_limits = false;
  o.fallback.kp = 30.0;
  o.fallback.kd = 3.0;
  return o;
}

inline plant::PlantNodeOptions plant_opts(double duration) {
  plant::PlantNodeOptions o;
  o.prefix = kPrefix;
  o.clock = plant::ClockMode::kLockstep;
  o.duration = duration;
  o.sender_id = kPlantSession;
  o.resend_interval = 1.0;  // memq loses nothing: a re-send would be a bug
  o.log_refusals = false;
  return o;
}

inline ControllerNodeOptions controller_opts() {
  ControllerNodeOptions o;
  o.prefix = kPrefix;
  o.clock = ControllerClock::kLockstep;
  // pd_gravity's K1, K2 as diagonals for the 2-link's inertias (M11 ~ 0.36, M22 ~ 0.017 kg m^2):
  // damping ratios ~0.6 on both joints, decay rates ~4/s and ~14/s.
  o.law = "pd_gravity";
  o.parameters = {{"kp", {20.0, 10.0}}, {"kd", {3.0, 0.5}}};
  o.sender_id = kControllerSession;
  o.max_torque_jump = 10.0;
  o.log = false;
  return o;
}

// A state of the 2-link arm from the plant session kPlantSession (two_link_state.hpp).
inline arm_state_t two_link_state(std::int64_t seq, double value = 0.0) {
  return test::two_link_state_from(kPlantSession, seq, value);
}

// A one-knot hold trajectory at q from the test's sender kTool: a set point as a reference.
inline reference_trajectory_t hold_reference(std::int64_t trajectory_id, std::int32_t version,
                                             const std::vector<double>& q) {
  reference_trajectory_t m;
  m.utime = 0;
  m.sender_id = kTool;
  m.seq = version;
  m.trajectory_id = trajectory_id;
  m.version = version;
  m.plan_request_id = 0;
  m.start_utime = 0;
  m.interpolation = reference_trajectory_t::INTERP_HOLD;
  m.qd_norm_bound = 0.0;
  m.num_joints = static_cast<std::int32_t>(q.size());
  m.joint_names = {"joint1", "joint2"};
  m.num_knots = 1;
  m.knots.resize(1);
  m.knots[0].t = 0.0;
  m.knots[0].num_joints = m.num_joints;
  m.knots[0].q = q;
  m.knots[0].qd.assign(q.size(), 0.0);
  m.knots[0].qdd.assign(q.size(), 0.0);
  return m;
}

template <typename T>
std::optional<T> decode(const lcm::ReceiveBuffer* rbuf) {
  return messages::decode<T>(rbuf->data, static_cast<int>(rbuf->data_size));
}

// What the test sees on the bus, and a script run on every new state.
struct Observer {
  lcm::LCM& lcm;
  std::vector<std::vector<std::uint8_t>> state_bytes;
  std::vector<arm_state_t> states;
  std::vector<arm_command_t> commands;
  std::vector<std::vector<std::uint8_t>> command_bytes;
  std::vector<controller_status_t> statuses;
  std::vector<lyapunov_report_t> reports;
  std::vector<refusal_t> refusals;
  std::vector<arm_msgs::stall_event_t> stalls;         // one per (sender, seq)
  std::vector<arm_msgs::stall_event_t> stall_resends;  // the same event again
  std::function<void(const arm_state_t&)> script;

  explicit Observer(lcm::LCM& l) : lcm(l) {
    const std::string p = kPrefix;
    lcm.subscribe(p + "/ARM_STATE", &Observer::on_state, this);
    lcm.subscribe(p + "/ARM_COMMAND", &Observer::on_command, this);
    lcm.subscribe(p + "/CONTROLLER_STATUS", &Observer::on_status, this);
    lcm.subscribe(p + "/LYAPUNOV", &Observer::on_lyapunov, this);
    lcm.subscribe(p + "/REFUSAL", &Observer::on_refusal, this);
    lcm.subscribe(p + "/ARM_STALL", &Observer::on_stall, this);
  }
  void on_stall(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto r = decode<arm_msgs::stall_event_t>(rbuf);
    ASSERT_TRUE(r);
    const bool again = std::any_of(stalls.begin(), stalls.end(), [&](const auto& s) {
      return s.sender_id == r->sender_id && s.seq == r->seq;
    });
    (again ? stall_resends : stalls).push_back(*r);
  }
  void objective(const task::Objective& o, std::int64_t seq = 0) {
    arm_msgs::task_objective_t m;
    m.utime = 0;
    m.sender_id = kTool;
    m.seq = seq;
    planner::wire::objective_to_message(o, "", Eigen::Vector3d::Zero(), m);
    lcm.publish(std::string(kPrefix) + "/ARM_OBJECTIVE", &m);
  }
  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto s = decode<arm_state_t>(rbuf);
    if (!s) return;  // the malformed states one test sends
    if (!states.empty() && s->seq == states.back().seq) return;  // a re-send
    const auto* b = static_cast<const std::uint8_t*>(rbuf->data);
    state_bytes.emplace_back(b, b + rbuf->data_size);
    states.push_back(*s);
    if (script) script(*s);
  }
  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto c = decode<arm_command_t>(rbuf);
    ASSERT_TRUE(c);
    commands.push_back(*c);
    const auto* b = static_cast<const std::uint8_t*>(rbuf->data);
    command_bytes.emplace_back(b, b + rbuf->data_size);
  }
  void on_status(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto s = decode<controller_status_t>(rbuf);
    ASSERT_TRUE(s);
    statuses.push_back(*s);
  }
  void on_lyapunov(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto r = decode<lyapunov_report_t>(rbuf);
    ASSERT_TRUE(r);
    reports.push_back(*r);
  }
  void on_refusal(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto r = decode<refusal_t>(rbuf);
    ASSERT_TRUE(r);
    refusals.push_back(*r);
  }

  void select(std::int64_t request, const std::string& law, const ParameterValues& values = {},
              std::int64_t apply_at_utime = 0) {
    controller_select_t m{};
    m.apply_at_utime = apply_at_utime;
    m.utime = 0;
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
    m.extra_config = "";
    lcm.publish(std::string(kPrefix) + "/CONTROLLER_SELECT", &m);
  }
  void set_point(const Eigen::Vector2d& q) {
    const reference_trajectory_t m = hold_reference(1, 0, {q[0], q[1]});
    lcm.publish(std::string(kPrefix) + "/ARM_REFERENCE", &m);
  }
  // A select whose num_params is -1 (lcm-gen's decode would throw) and 7 bytes of garbage.
  void malformed_selects() {
    controller_select_t m{};
    m.apply_at_utime = 0;
    m.utime = 0;
    m.seq = 0;
    m.sender_id = kTool;
    m.request_id = 1000;
    m.action = controller_select_t::ACTION_SELECT;
    m.law_name = "pd_gravity";
    m.num_params = 0;
    std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
    m.encode(b.data(), 0, static_cast<int>(b.size()));
    const std::size_t at = 8 + 4 * 8 + 4 + 4 + m.law_name.size() + 1;
    for (std::size_t k = 0; k < 4; ++k) b[at + k] = 0xff;
    const std::string ch = std::string(kPrefix) + "/CONTROLLER_SELECT";
    lcm.publish(ch, b.data(), static_cast<unsigned int>(b.size()));
    const std::uint8_t junk[7] = {1, 2, 3, 4, 5, 6, 7};
    lcm.publish(ch, junk, sizeof junk);
  }
};

}  // namespace arm::controller::memq_testing
