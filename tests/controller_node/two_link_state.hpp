// A plant state of the 2-link arm for the controller's tests (the core's and the memq nodes').
#pragma once

#include <cstdint>

#include "arm_msgs/arm_state_t.hpp"

namespace arm::controller::test {

/// A state of seq `seq` from plant session `sender`: utime = sim_utime = 1 ms x seq, every
/// joint quantity `value`, no flags.
inline arm_msgs::arm_state_t two_link_state_from(std::int64_t sender, std::int64_t seq,
                                                 double value = 0.0) {
  arm_msgs::arm_state_t s{};
  s.utime = 1000 * seq;
  s.sim_utime = s.utime;
  s.sender_id = sender;
  s.seq = seq;
  s.num_joints = 2;
  s.joint_names = {"joint1", "joint2"};
  for (auto* v : {&s.q, &s.qd, &s.motor_q, &s.motor_qd, &s.tau_measured, &s.tau_applied,
                  &s.voltage_applied, &s.motor_current})
    v->assign(2, value);
  s.joint_flags.assign(2, 0);
  return s;
}

}  // namespace arm::controller::test
