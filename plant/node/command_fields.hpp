// The arm_command_t -> CommandFields copy the arm-plant node makes before CommandGate::offer, as
// one function so that armlog's resim and the fuzz harness judge a command with the node's own
// mapping (a copy of it in each could drift from the node unnoticed).
#pragma once

#include "arm_msgs/arm_command_t.hpp"
#include "command_gate.hpp"

namespace arm::plant {

/// The fields of `msg` the gate looks at. `values` views msg.value: keep msg alive while the
/// result is used.
CommandFields command_fields(const arm_msgs::arm_command_t& msg);

}  // namespace arm::plant
