// A bounds-checked cursor over an LCM-encoded buffer, for checking a received message's array
// counts against its size before lcm-gen's decode() runs (decode resizes vectors to the received
// count before it finds the buffer short, so a short message claiming 10^8 elements would
// allocate gigabytes). LCM encodes big-endian; a string is an int32 length (including the NUL)
// followed by that many bytes. Header-only, no LCM.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>

namespace arm::messages::wire {

struct Reader {
  const unsigned char* b;
  int size;
  int pos = 0;

  [[nodiscard]] int left() const { return size - pos; }
  bool i32(std::int32_t& out) {
    if (left() < 4) return false;
    const unsigned char* p = b + pos;
    const std::uint32_t u = (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) |
                            (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
    std::memcpy(&out, &u, sizeof out);
    pos += 4;
    return true;
  }
  bool skip(int n) {
    if (n < 0 || left() < n) return false;
    pos += n;
    return true;
  }
  bool string() {
    std::int32_t len = 0;
    if (!i32(len)) return false;
    return len >= 1 && skip(len);
  }
};

/// Reads the 8-byte type fingerprint; why it is not `expected`, or nullopt.
inline std::optional<std::string> fingerprint(Reader& r, std::int64_t expected) {
  if (r.size < 8)
    return fmt::format("{} bytes is shorter than the 8-byte type fingerprint", r.size);
  std::int32_t hi = 0, lo = 0;
  r.i32(hi);
  r.i32(lo);
  const std::uint64_t got =
      (std::uint64_t{static_cast<std::uint32_t>(hi)} << 32) | static_cast<std::uint32_t>(lo);
  if (got != static_cast<std::uint64_t>(expected)) {
    return fmt::format("type fingerprint {:#018x} is not the expected {:#018x}", got,
                       static_cast<std::uint64_t>(expected));
  }
  return std::nullopt;
}

/// `count` elements of at least `min_bytes` each must fit in what is left.
inline std::optional<std::string> fits(const std::string& field, std::int32_t count,
                                       std::int64_t min_bytes, const Reader& r) {
  if (count < 0) return fmt::format("{} is {} (negative)", field, count);
  if (std::int64_t{count} * min_bytes > r.left()) {
    return fmt::format("{} is {}, which needs at least {} bytes, but only {} follow", field, count,
                       std::int64_t{count} * min_bytes, r.left());
  }
  return std::nullopt;
}

/// For an arm_state_t buffer (`hash` = arm_state_t::getHash()): why its num_joints cannot fit the
/// buffer (each joint needs a name of >= 5 bytes, 8 doubles and one int32 flag word), or its
/// num_contacts the rest (each contact_t is 3 int32 and 11 doubles, 100 bytes), or nullopt.
/// Every receiver of states checks this before decoding (a 100-byte state claiming 10^8 joints
/// otherwise makes decode() allocate gigabytes).
inline std::optional<std::string> state_counts_problem(const void* data, int size,
                                                       std::int64_t hash) {
  Reader r{static_cast<const unsigned char*>(data), size};
  if (auto bad = fingerprint(r, hash)) return bad;
  // 8 int64 (utime .. last_command_sender_id), applied_mode, arm_flags, 3 int64 counters
  if (!r.skip(8 * 8 + 4 + 4 + 3 * 8)) return std::nullopt;
  std::int32_t n = 0;
  if (!r.i32(n)) return std::nullopt;
  if (auto bad = fits("num_joints", n, 5 + 8 * 8 + 4, r)) return bad;
  for (std::int32_t i = 0; i < n; ++i) {
    if (!r.string()) return std::nullopt;  // short or malformed: decode() says so
  }
  if (!r.skip(n * (8 * 8 + 4))) return std::nullopt;
  std::int32_t c = 0;
  if (!r.i32(c)) return std::nullopt;
  return fits("num_contacts", c, 3 * 4 + 11 * 8, r);
}

/// For a parameter_estimate_t buffer: why its num_entries cannot fit the buffer (each entry
/// needs two strings of >= 1 byte plus their lengths, estimate and truth doubles and an adapted
/// byte), or nullopt. Receivers (the run report, armlog) check this before decoding.
inline std::optional<std::string> estimate_counts_problem(const void* data, int size,
                                                          std::int64_t hash) {
  Reader r{static_cast<const unsigned char*>(data), size};
  if (auto bad = fingerprint(r, hash)) return bad;
  // header (3 int64), law_name, state_seq, state_sender_id
  if (!r.skip(3 * 8) || !r.string() || !r.skip(2 * 8)) return std::nullopt;
  std::int32_t n = 0;
  if (!r.i32(n)) return std::nullopt;
  return fits("num_entries", n, 2 * 5 + 8 + 8 + 1, r);
}

/// For a lyapunov_report_t buffer: why its num_joints cannot fit the buffer (q_desired and
/// qd_desired, 8 bytes each per joint), or nullopt. Every receiver of reports (the viewer, the
/// run report, armlog) checks this before decoding.
inline std::optional<std::string> lyapunov_counts_problem(const void* data, int size,
                                                          std::int64_t hash) {
  Reader r{static_cast<const unsigned char*>(data), size};
  if (auto bad = fingerprint(r, hash)) return bad;
  // header (3 int64), law_name, citation, state_seq, objective_id, trajectory_id, v_unit,
  // v .. ultimate_bound (8 doubles)
  if (!r.skip(3 * 8) || !r.string() || !r.string() || !r.skip(3 * 8) || !r.string() ||
      !r.skip(8 * 8))
    return std::nullopt;  // short: decode() says so
  std::int32_t n = 0;
  if (!r.i32(n)) return std::nullopt;
  return fits("num_joints", n, 2 * 8, r);
}

}  // namespace arm::messages::wire
