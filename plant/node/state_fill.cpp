#include "state_fill.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

namespace arm::plant {

namespace {

using arm_msgs::arm_state_t;

static_assert(static_cast<int>(Contact::Other::kObstacle) == arm_msgs::contact_t::OTHER_OBSTACLE);
static_assert(static_cast<int>(Contact::Other::kLink) == arm_msgs::contact_t::OTHER_LINK);
static_assert(static_cast<int>(Contact::Other::kBase) == arm_msgs::contact_t::OTHER_BASE);

template <typename V>
void fill(std::vector<V>& out, const Eigen::VectorXd& v) {
  out.resize(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i)
    out[static_cast<std::size_t>(i)] = static_cast<V>(v[i]);
}

}  // namespace

void fill_state(arm_state_t& s, const Plant& plant, const CommandGate& gate,
                const StateStamp& stamp) {
  const Measurement& meas = plant.measurement();
  s.utime = stamp.utime;
  s.sender_id = stamp.sender_id;
  s.seq = stamp.seq;
  s.session_nonce = stamp.session_nonce;
  s.sim_utime = std::llround(static_cast<double>(plant.step_count()) * plant.dt() * 1e6);
  s.step_count = plant.step_count();
  s.last_command_seq = stamp.last_command_seq;
  s.last_command_sender_id = stamp.last_command_sender_id;
  s.applied_mode = stamp.applied_mode;
  int flags = 0;
  if (gate.in_fallback()) flags |= arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK;
  if (stamp.invalid_command) flags |= arm_state_t::ARM_FLAG_INVALID_COMMAND;
  if (stamp.paused) flags |= arm_state_t::ARM_FLAG_PAUSED;
  if (stamp.lockstep) flags |= arm_state_t::ARM_FLAG_LOCKSTEP;
  if (!gate.has_command()) flags |= arm_state_t::ARM_FLAG_NO_COMMAND;
  if (stamp.reset) flags |= arm_state_t::ARM_FLAG_RESET;
  if (gate.in_fallback() && gate.has_command() && !gate.command_armed())
    flags |= arm_state_t::ARM_FLAG_DISARMED;
  s.arm_flags = flags;
  s.num_commands_applied = gate.num_accepted();
  s.num_commands_refused = gate.num_refused() + stamp.refused_before_gate;
  s.num_watchdog_trips = gate.num_watchdog_trips();
  s.num_joints = plant.dof();
  fill(s.q, meas.q);
  fill(s.qd, meas.qd);
  fill(s.motor_q, meas.motor_q);
  fill(s.motor_qd, meas.motor_qd);
  fill(s.tau_measured, meas.tau_measured);
  fill(s.tau_applied, meas.tau_applied);
  fill(s.voltage_applied, meas.voltage_applied);
  fill(s.motor_current, meas.current);
  s.joint_flags.resize(static_cast<std::size_t>(plant.dof()));
  for (int i = 0; i < plant.dof(); ++i)
    s.joint_flags[static_cast<std::size_t>(i)] = meas.joint_flags[i];
  const std::vector<Contact>& contacts = plant.contacts();
  s.num_contacts = static_cast<std::int32_t>(contacts.size());
  s.contacts.resize(contacts.size());
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const Contact& c = contacts[k];
    arm_msgs::contact_t& m = s.contacts[k];
    m.link = c.link;
    m.other_kind = static_cast<std::int32_t>(c.other);  // Contact::Other's codes are OTHER_*'s
    m.other = c.other_index;
    for (int a = 0; a < 3; ++a) {
      m.position[a] = c.position[a];
      m.normal[a] = c.normal[a];
      m.force[a] = c.force[a];
    }
    m.depth = c.depth;
    m.normal_force = c.normal_force;
  }
}

}  // namespace arm::plant
