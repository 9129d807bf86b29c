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
    if (auto bad = fits(fmt::format("knots[{}].num_joints", k), nj, kKnotBytesPerJoint, r))
      return bad;
    if (!r.skip(nj * static_cast<int>(kKnotBytesPerJoint))) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace arm::controller::wire
