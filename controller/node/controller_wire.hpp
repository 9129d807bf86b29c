// Array counts of received controller inputs, checked against the buffer size before lcm-gen's
// decode() runs (it resizes vectors to the received count before it finds the buffer short, so a
// short message claiming 10^8 joints would allocate gigabytes). Each function returns why the
// buffer cannot be the message it claims, or nullopt if the counts fit (or the buffer is too short
// to tell: decode then refuses it itself).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace arm::controller::wire {

std::optional<std::string> state_counts_problem(const void* data, int size, std::int64_t hash);
std::optional<std::string> select_counts_problem(const void* data, int size, std::int64_t hash);
std::optional<std::string> reference_counts_problem(const void* data, int size, std::int64_t hash);

/// The (sender_id, trajectory_id, version) of an encoded reference_trajectory_t, read from its
/// header without decoding the knots; nullopt when the buffer is too short (call it after
/// reference_counts_problem, which checks the fingerprint).
struct ReferenceKey {
  std::int64_t sender_id = 0;
  std::int64_t trajectory_id = 0;
  std::int32_t version = -1;
};
std::optional<ReferenceKey> reference_key(const void* data, int size);

}  // namespace arm::controller::wire
