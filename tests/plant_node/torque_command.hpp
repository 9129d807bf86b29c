// A torque command answering a plant state, as a controller sends it (the plant tests' clients).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"

namespace arm::plant::testing {

/// Answers `s` with `tau` [N m] from controller session `sender` (seq `seq`); unarmed: no law.
inline arm_msgs::arm_command_t torque_command(const arm_msgs::arm_state_t& s,
                                              const Eigen::VectorXd& tau, std::int64_t sender,
                                              std::int64_t seq, bool armed,
                                              const std::string& law) {
  arm_msgs::arm_command_t c{};
  c.utime = s.utime;
  c.sender_id = sender;
  c.seq = seq;
  c.state_seq = s.seq;
  c.state_sender_id = s.sender_id;
  c.state_nonce = s.session_nonce;
  c.armed = armed ? 1 : 0;
  c.mode = arm_msgs::arm_command_t::MODE_TORQUE;
  c.controller_name = "test";
  c.law_name = armed ? law : "";
  c.num_joints = static_cast<std::int32_t>(tau.size());
  c.value.assign(tau.data(), tau.data() + tau.size());
  return c;
}

}  // namespace arm::plant::testing
