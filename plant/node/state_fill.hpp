// arm_state_t from the plant's measurement, its CommandGate and the node's per-state fields: the
// plant node's publish_state and armlog resim fill their states with it, so a resim's states are
// the node's by construction. Pure: no LCM calls (the generated message type only).
#pragma once

#include <cstdint>

#include "arm/plant/plant.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "command_gate.hpp"

namespace arm::plant {

/// What the node adds to the plant and the gate for one state.
struct StateStamp {
  std::int64_t utime = 0;  ///< [us] the node's clock (lockstep: sim time)
  std::int64_t sender_id = 0, seq = 0, session_nonce = 0;
  std::int64_t last_command_seq = -1, last_command_sender_id = 0;
  int applied_mode = 0;          ///< arm_state_t.applied_mode of the last step
  bool lockstep = false;         ///< ARM_FLAG_LOCKSTEP
  bool invalid_command = false;  ///< a command was refused since the last state
  bool paused = false;           ///< ARM_FLAG_PAUSED
  bool reset = false;            ///< the state follows a reset (ARM_FLAG_RESET)
  /// commands refused before the gate saw them (undecodable, unauthenticated)
  std::int64_t refused_before_gate = 0;
};

/// Fills every field of `s` but joint_names (the caller sets them once).
void fill_state(arm_msgs::arm_state_t& s, const Plant& plant, const CommandGate& gate,
                const StateStamp& stamp);

}  // namespace arm::plant
