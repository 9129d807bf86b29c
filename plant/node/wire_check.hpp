// Array counts of an encoded message, checked against the buffer before lcm-gen's decode() runs.
// decode() in LCM 1.3.1 resizes a vector to the received count before it finds out that the
// buffer is too short, so a 20-byte message claiming 100 million joints allocates (and zero-fills)
// 800 MB. These functions read the counts straight from the wire format and say why a message
// cannot be what it claims; the node refuses it as REASON_DECODE_FAILED without decoding.
//
// Wire format (LCM): 8-byte type fingerprint, then the fields in order, big-endian; int8 for a
// boolean, int32 length (including the NUL) then the bytes for a string.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace arm::plant {

/// For an arm_command_t buffer (`fingerprint` = arm_command_t::getHash()): a message if the
/// fingerprint differs, if num_joints or mac_length is negative or needs more bytes than
/// the buffer has after it; nullopt if the counts fit or the buffer is too short to tell (decode
/// then refuses it itself).
std::optional<std::string> command_counts_problem(const void* data, int size,
                                                  std::int64_t fingerprint);

/// The same for a sim_control_t buffer (num_joints, then q and qd).
std::optional<std::string> sim_control_counts_problem(const void* data, int size,
                                                      std::int64_t fingerprint);

}  // namespace arm::plant
