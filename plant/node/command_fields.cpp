#include "command_fields.hpp"

#include <span>

namespace arm::plant {

CommandFields command_fields(const arm_msgs::arm_command_t& msg) {
  CommandFields f;
  f.sender_id = msg.sender_id;
  f.seq = msg.seq;
  f.state_seq = msg.state_seq;
  f.state_sender_id = msg.state_sender_id;
  f.state_nonce = msg.state_nonce;
  f.armed = msg.armed != 0;
  f.mode = msg.mode;
  f.values = std::span<const double>(msg.value.data(), msg.value.size());
  return f;
}

}  // namespace arm::plant
