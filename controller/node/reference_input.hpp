// An encoded reference_trajectory_t turned into the knots the controller follows, or the reason
// it is refused: decode, field checks (ids, joint names and count, interpolation code, knot
// counts, finite values, strictly increasing times) and Theorem 4's speed bound. Pure: no LCM,
// no node state, so the node can run it in its handler or on its reference-decoding thread
// (reference_decoder.hpp) with the same result.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "arm/controller/reference_trajectory.hpp"

namespace arm::controller {

/// Why a reference was refused: the fields of a refusal_t (reason: its REASON_* code).
struct ReferenceRefusal {
  std::int64_t sender_id = 0;
  std::int64_t seq = -1;
  int reason = 0;
  std::string field;
  std::string text;
};

/// A decoded, checked trajectory, ready to be followed.
struct PreparedReference {
  std::int64_t sender_id = 0;
  std::int64_t trajectory_id = 0;
  std::int32_t version = 0;
  std::int64_t start_utime = 0;  ///< [us] state time; 0 = at the first state after it is taken
  Interpolation interpolation = Interpolation::kHold;
  double speed_bound = 0.0;  ///< [rad/s] Theorem 4's delta_0: the sender's, or the knots'
  std::vector<TrajectoryKnot> knots;
};

using ReferenceResult = std::variant<PreparedReference, ReferenceRefusal>;

/// `joint_names`: the robot's, in order (a reference must name exactly these); `robot`: its name,
/// for the refusal texts. Call it after wire::reference_counts_problem has passed the buffer.
ReferenceResult prepare_reference(const void* data, int size, const std::string& robot,
                                  const std::vector<std::string>& joint_names);

}  // namespace arm::controller
