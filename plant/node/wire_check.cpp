#include "wire_check.hpp"

#include <fmt/format.h>

#include <cstring>

namespace arm::plant {

namespace {

// Reads a big-endian int32 at `pos`; false if it does not fit.
bool read_i32(const void* data, int size, int pos, std::int32_t& out) {
  if (pos < 0 || size - pos < 4) return false;
  const auto* b = static_cast<const unsigned char*>(data) + pos;
  const std::uint32_t u = (std::uint32_t{b[0]} << 24) | (std::uint32_t{b[1]} << 16) |
                          (std::uint32_t{b[2]} << 8) | std::uint32_t{b[3]};
  std::memcpy(&out, &u, sizeof out);
  return true;
}

// Skips one encoded string at `pos`; false if its length is invalid or runs past the end.
bool skip_string(const void* data, int size, int& pos) {
  std::int32_t len = 0;
  if (!read_i32(data, size, pos, len)) return false;
  pos += 4;
  if (len < 1 || len > size - pos) return false;
  pos += len;
  return true;
}

std::optional<std::string> check_count(std::int32_t count, int arrays, int size, int pos) {
  if (count < 0) return fmt::format("num_joints is {} (negative)", count);
  const std::int64_t needed = std::int64_t{count} * 8 * arrays;
  if (needed > size - pos) {
    return fmt::format("num_joints is {}, which needs {} bytes, but only {} follow", count, needed,
                       size - pos);
  }
  return std::nullopt;
}

std::optional<std::string> check_fingerprint(const void* data, int size, std::int64_t expected) {
  if (size < 8) return fmt::format("{} bytes is shorter than the 8-byte type fingerprint", size);
  std::int32_t hi = 0, lo = 0;
  read_i32(data, size, 0, hi);
  read_i32(data, size, 4, lo);
  const std::uint64_t got =
      (std::uint64_t{static_cast<std::uint32_t>(hi)} << 32) | static_cast<std::uint32_t>(lo);
  if (got != static_cast<std::uint64_t>(expected)) {
    return fmt::format(
        "type fingerprint {:#018x} is not the expected {:#018x} (another message type, or "
        "messages built from other .lcm files)",
        got, static_cast<std::uint64_t>(expected));
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> command_counts_problem(const void* data, int size,
                                                  std::int64_t fingerprint) {
  if (auto bad = check_fingerprint(data, size, fingerprint)) return bad;
  // fingerprint 8, utime, sender_id, seq, state_seq, state_sender_id, state_nonce (6 x 8),
  // armed 1, mode 4
  int pos = 8 + 6 * 8 + 1 + 4;
  if (!skip_string(data, size, pos)) return std::nullopt;  // controller_name
  if (!skip_string(data, size, pos)) return std::nullopt;  // law_name
  std::int32_t n = 0;
  if (!read_i32(data, size, pos, n)) return std::nullopt;
  if (auto bad = check_count(n, 1, size, pos + 4)) return bad;
  // then value[n] and the authentication tag's length, mac_length bytes after it
  pos += 4 + 8 * n;
  std::int32_t mac = 0;
  if (!read_i32(data, size, pos, mac)) return std::nullopt;
  if (mac < 0 || mac > size - pos - 4) {
    return fmt::format("mac_length is {}, but {} bytes follow", mac, size - pos - 4);
  }
  return std::nullopt;
}

std::optional<std::string> sim_control_counts_problem(const void* data, int size,
                                                      std::int64_t fingerprint) {
  if (auto bad = check_fingerprint(data, size, fingerprint)) return bad;
  // fingerprint 8, utime, sender_id, seq, request_id (4 x 8), action 4, step_count 4
  const int pos = 8 + 4 * 8 + 4 + 4;
  std::int32_t n = 0;
  if (!read_i32(data, size, pos, n)) return std::nullopt;
  return check_count(n, 2, size, pos + 4);
}

}  // namespace arm::plant
