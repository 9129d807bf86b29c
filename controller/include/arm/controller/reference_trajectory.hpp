// Sampling a joint-space reference trajectory (reference_trajectory_t's knots) at a time: the one
// function the controller node and armlog's replay both use, so they cannot drift apart.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "arm/controller/control_law.hpp"

namespace arm::controller {

struct TrajectoryKnot {
  double t = 0.0;              ///< [s] from the trajectory's start
  Eigen::VectorXd q, qd, qdd;  ///< [rad], [rad/s], [rad/s^2]
};

/// Between consecutive knots; the codes equal reference_trajectory_t's INTERP_* constants.
enum class Interpolation : int { kHold = 1, kLinear = 2, kCubic = 3, kQuintic = 4 };

/// The reference at time t [s] from the start. Before the first knot: the first knot (as the
/// message documents); after the last: its q with zero qd and qdd. Between knots k and k+1:
/// kHold keeps knot k's q with zero qd, qdd; kLinear interpolates q (qd the slope, qdd 0);
/// kCubic is the Hermite cubic through (q, qd) at both knots, kQuintic the Hermite quintic
/// through (q, qd, qdd) at both, with their exact derivatives. `knots` must be non-empty with
/// strictly increasing t (the node checks both on receipt).
Reference sample_trajectory(const std::vector<TrajectoryKnot>& knots, Interpolation interpolation,
                            double t);

/// A bound on |q_r'(t)| over the whole trajectory (Theorem 4's delta_0): exact for kHold (0) and
/// kLinear (the largest slope); for kCubic and kQuintic the largest |qd| over the knots and 16
/// samples per segment (a sampled estimate).
double trajectory_speed_bound(const std::vector<TrajectoryKnot>& knots,
                              Interpolation interpolation);

}  // namespace arm::controller
