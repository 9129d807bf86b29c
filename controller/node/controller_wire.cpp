#include "controller_wire.hpp"

#include <fmt/format.h>

#include "arm/messages/wire_reader.hpp"

namespace arm::controller::wire {
namespace {

using messages::wire::fingerprint;
using messages::wire::fits;
using messages::wire::Reader;

constexpr std::int64_t kKnotBytesPerJoint = 24;  // q, qd, qdd: 3 doubles

}  // namespace

std::optional<std::string> state_counts_problem(const void* data, int size, std::int64_t hash) {
  return messages::wire::state_counts_problem(data, size, hash);
}

std::optional<std::string> select_counts_problem(const void* data, int size, std::int64_t hash) {
  Reader r{static_cast<const unsigned char*>(data), size};
  if (auto bad = fingerprint(r, hash)) return bad;
  if (!r.skip(4 * 8 + 4) || !r.string()) return std::nullopt;  // header, request_id, action, law
  std::int32_t n = 0;
  if (!r.i32(n)) return std::nullopt;
  if (auto bad = fits("num_params", n, 5 + 8, r)) return bad;
  for (std::int32_t i = 0; i < n; ++i) {
    if (!r.string()) return std::nullopt;
  }
  // the values, apply_at_utime, extra_config, then the authentication tag
  if (!r.skip(8 * n + 8) || !r.string()) return std::nullopt;
  std::int32_t mac = 0;
  if (!r.i32(mac)) return std::nullopt;
  return fits("mac_length", mac, 1, r);
}

std::optional<std::string> reference_counts_problem(const void* data, int size, std::int64_t hash) {
  Reader r{static_cast<const unsigned char*>(data), size};
  if (auto bad = fingerprint(r, hash)) return bad;
  // header (3 int64), trajectory_id, version, plan_request_id, start_utime, interpolation, bound
  if (!r.skip(3 * 8 + 8 + 4 + 8 + 8 + 4 + 8)) return std::nullopt;
  std::int32_t n = 0;
  if (!r.i32(n)) return std::nullopt;
  if (auto bad = fits("num_joints", n, 5, r)) return bad;
  for (std::int32_t i = 0; i < n; ++i) {
    if (!r.string()) return std::nullopt;
  }
  std::int32_t knots = 0;
  if (!r.i32(knots)) return std::nullopt;
  if (auto bad = fits("num_knots", knots, 8 + 4, r)) return bad;
  for (std::int32_t k = 0; k < knots; ++k) {
    std::int32_t nj = 0;
    if (!r.skip(8) || !r.i32(nj)) return std::nullopt;
    // (the field name is formatted only for a refusal: 20,000 knots would cost 20,000 strings)
    if (nj < 0 || std::int64_t{nj} * kKnotBytesPerJoint > r.left())
      return fits(fmt::format("knots[{}].num_joints", k), nj, kKnotBytesPerJoint, r);
    if (!r.skip(nj * static_cast<int>(kKnotBytesPerJoint))) return std::nullopt;
  }
  return std::nullopt;
}

std::optional<ReferenceKey> reference_key(const void* data, int size) {
  Reader r{static_cast<const unsigned char*>(data), size};
  auto i64 = [&r](std::int64_t& out) {
    std::int32_t hi = 0, lo = 0;
    if (!r.i32(hi) || !r.i32(lo)) return false;
    out = static_cast<std::int64_t>((std::uint64_t{static_cast<std::uint32_t>(hi)} << 32U) |
                                    static_cast<std::uint32_t>(lo));
    return true;
  };
  ReferenceKey k;
  std::int64_t seq = 0;
  // fingerprint, utime, sender_id, seq, trajectory_id, version
  if (!r.skip(8 + 8) || !i64(k.sender_id) || !i64(seq) || !i64(k.trajectory_id) ||
      !r.i32(k.version)) {
    return std::nullopt;
  }
  return k;
}

}  // namespace arm::controller::wire
