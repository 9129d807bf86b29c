// The joint reference the controller follows: a fixed set point, or a received trajectory
// sampled at state time (controller::sample_trajectory). Pure: the controller core, the node's
// reference thread and armlog replay-controller share it, so all of them follow the same rules:
//  - a trajectory is taken unless it is a re-send (same sender and trajectory, version not higher);
//  - a trajectory whose start_utime is 0 starts at the first state it is sampled at;
//  - a set point drops the trajectory and bumps the generation (so a reference still being
//    decoded, which arrived before the set point, is superseded by it).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "arm/controller/control_law.hpp"
#include "arm/controller/reference_trajectory.hpp"
#include "controller_wire.hpp"
#include "reference_input.hpp"

namespace arm::controller {

/// `k` is `held` again, or older: same sender and trajectory, version not higher (a re-send).
bool not_newer(const wire::ReferenceKey& k, const wire::ReferenceKey& held);

class ReferenceInForce {
 public:
  /// `dof`: the robot's joints. No set point until set_point() or hold() gives one.
  explicit ReferenceInForce(int dof) : dof_(dof) {}

  /// The reference at state time `utime` [us], without an objective: the trajectory's sample,
  /// or the set point with zero velocity and acceleration. Resolves a "start now" trajectory.
  Reference at(std::int64_t utime);
  /// The set point becomes `q` [rad] (dof entries) and the trajectory, if any, is dropped.
  void hold(const Eigen::VectorXd& q);
  /// The set point without dropping anything (the first state's q when none was given).
  void set_point(const Eigen::VectorXd& q) { set_point_ = q; }
  [[nodiscard]] bool has_set_point() const { return set_point_.size() != 0; }
  /// Takes `p` unless it is a re-send of the trajectory in force; true if taken.
  bool take(PreparedReference p);

  /// The trajectory in force (sender_id 0, trajectory_id 0, version -1 when none).
  [[nodiscard]] wire::ReferenceKey key() const { return {sender_, trajectory_id_, version_}; }
  [[nodiscard]] bool following_trajectory() const { return !knots_.empty(); }
  [[nodiscard]] std::int64_t trajectory_id() const { return trajectory_id_; }
  [[nodiscard]] std::int32_t version() const { return version_; }
  /// [us] the trajectory's start (0 until resolved at the first state after it was taken).
  [[nodiscard]] std::int64_t start_utime() const { return start_utime_; }
  /// A trajectory held in steps (hold interpolation, several distinct knots): not C1.
  [[nodiscard]] bool stepped() const { return !knots_.empty() && stepped_; }
  /// [rad/s] Theorem 4's delta_0 of the trajectory in force; 0 for a set point.
  [[nodiscard]] double speed_bound() const { return knots_.empty() ? 0.0 : speed_bound_; }
  /// +1 at every hold(): a reference that arrived under an older generation is superseded.
  [[nodiscard]] std::uint64_t generation() const { return generation_; }
  /// The reference changed since clear_changed() (V is not differenced across the change).
  [[nodiscard]] bool changed() const { return changed_; }
  void clear_changed() { changed_ = false; }

 private:
  int dof_;
  Eigen::VectorXd set_point_;
  std::int64_t sender_ = 0, trajectory_id_ = 0;
  std::int32_t version_ = -1;
  std::int64_t start_utime_ = 0;  // 0: resolve at the next sample
  std::vector<TrajectoryKnot> knots_;
  Interpolation interpolation_ = Interpolation::kHold;
  double speed_bound_ = 0.0;
  std::uint64_t generation_ = 0;
  bool stepped_ = false;
  bool changed_ = false;
};

}  // namespace arm::controller
