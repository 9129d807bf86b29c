#include "reference_input.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <cmath>

#include "arm/messages/decode.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"

namespace arm::controller {

using arm_msgs::reference_trajectory_t;
using arm_msgs::refusal_t;

ReferenceResult prepare_reference(const void* data, int size, const std::string& robot,
                                  const std::vector<std::string>& joint_names) {
  std::string why;
  const auto m = messages::decode<reference_trajectory_t>(data, size, &why);
  if (!m) return ReferenceRefusal{0, -1, refusal_t::REASON_DECODE_FAILED, "", why};
  const int n = static_cast<int>(joint_names.size());
  auto no = [&](int reason, std::string field, std::string text) -> ReferenceResult {
    return ReferenceRefusal{m->sender_id, m->seq, reason, std::move(field), std::move(text)};
  };
  if (m->sender_id <= 0 || m->trajectory_id <= 0 || m->version < 0) {
    return no(refusal_t::REASON_OUT_OF_RANGE, "trajectory_id",
              "sender_id and trajectory_id must be > 0 and version >= 0");
  }
  if (m->num_joints != n) {
    return no(refusal_t::REASON_SIZE_MISMATCH, "num_joints",
              fmt::format("{} joints, but robot '{}' has {}", m->num_joints, robot, n));
  }
  for (int i = 0; i < n; ++i) {
    const std::string& expected = joint_names[static_cast<std::size_t>(i)];
    if (m->joint_names[static_cast<std::size_t>(i)] != expected) {
      return no(refusal_t::REASON_UNKNOWN_NAME, fmt::format("joint_names[{}]", i),
                fmt::format("'{}' is not joint {} '{}'",
                            m->joint_names[static_cast<std::size_t>(i)], i, expected));
    }
  }
  if (m->interpolation < reference_trajectory_t::INTERP_HOLD ||
      m->interpolation > reference_trajectory_t::INTERP_QUINTIC) {
    return no(refusal_t::REASON_UNKNOWN_CODE, "interpolation",
              fmt::format("code {}", m->interpolation));
  }
  if (m->num_knots < 1) {
    return no(refusal_t::REASON_SIZE_MISMATCH, "num_knots", "a trajectory needs at least one knot");
  }
  PreparedReference out;
  out.knots.reserve(static_cast<std::size_t>(m->num_knots));
  for (int k = 0; k < m->num_knots; ++k) {
    const auto& src = m->knots[static_cast<std::size_t>(k)];
    if (src.num_joints != n) {
      return no(refusal_t::REASON_SIZE_MISMATCH, fmt::format("knots[{}].num_joints", k),
                fmt::format("{}, expected {}", src.num_joints, n));
    }
    TrajectoryKnot knot;
    knot.t = src.t;
    knot.q = Eigen::Map<const Eigen::VectorXd>(src.q.data(), n);
    knot.qd = Eigen::Map<const Eigen::VectorXd>(src.qd.data(), n);
    knot.qdd = Eigen::Map<const Eigen::VectorXd>(src.qdd.data(), n);
    if (m->interpolation == reference_trajectory_t::INTERP_HOLD) {
      knot.qd.setZero();
      knot.qdd.setZero();
    }
    if (!std::isfinite(knot.t) || !knot.q.allFinite() || !knot.qd.allFinite() ||
        !knot.qdd.allFinite()) {
      return no(refusal_t::REASON_NOT_FINITE, fmt::format("knots[{}]", k),
                "a value is NaN or infinite");
    }
    if (k > 0 && !(knot.t > out.knots.back().t)) {
      return no(refusal_t::REASON_INCONSISTENT, fmt::format("knots[{}].t", k),
                "knot times must increase strictly");
    }
    out.knots.push_back(std::move(knot));
  }
  out.sender_id = m->sender_id;
  out.trajectory_id = m->trajectory_id;
  out.version = m->version;
  out.start_utime = m->start_utime;
  out.interpolation = static_cast<Interpolation>(m->interpolation);
  // delta_0 for Theorem 4: the sender's bound, or what the knots imply.
  out.speed_bound = std::isfinite(m->qd_norm_bound) && m->qd_norm_bound >= 0.0
                        ? m->qd_norm_bound
                        : trajectory_speed_bound(out.knots, out.interpolation);
  return out;
}

}  // namespace arm::controller
