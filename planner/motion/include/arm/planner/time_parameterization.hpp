// Time parameterization of a piecewise-straight joint-space path within per-joint velocity and
// acceleration limits: a synchronised trapezoid (or triangle) per segment, at rest at every
// waypoint. For a path with corners this is the time-optimal exact path following: a corner
// can only be passed at zero speed with bounded acceleration, and on each straight segment the
// bang-coast-bang profile of the path parameter at its largest feasible speed and acceleration
// is the fastest one.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace arm::planner {

/// A knot of reference_trajectory_t: at time t [s] the position q [rad], velocity qd [rad/s]
/// and acceleration qdd [rad/s^2]. qdd at a knot where the acceleration jumps (every phase
/// boundary) is the acceleration of the phase that starts there; the last knot has qdd = 0.
struct TrajectoryKnot {
  double t = 0.0;
  Eigen::VectorXd q, qd, qdd;
};

/// Knots at every phase boundary (start, end of acceleration, end of cruise, end of each
/// segment). Within a phase q(t) is quadratic, so the cubic Hermite on (q, qd) between
/// consecutive knots (reference_trajectory_t's INTERP_CUBIC) reproduces the profile exactly;
/// |qd_i| <= velocity_limits[i] and |qdd_i| <= acceleration_limits[i] hold everywhere.
/// Repeated waypoints are skipped; a single waypoint gives one knot at rest. Throws
/// std::invalid_argument for an empty path, wrong sizes, non-finite values or limits <= 0.
std::vector<TrajectoryKnot> parameterize_trapezoidal(const std::vector<Eigen::VectorXd>& waypoints,
                                                     const Eigen::VectorXd& velocity_limits,
                                                     const Eigen::VectorXd& acceleration_limits);

/// The same trajectory with knots also every `interval` [s]: the knots at t = k interval
/// (k = 1, 2, ... while k interval < the last knot's t) are inserted between the given ones, each
/// sampled exactly from the cubic Hermite on (q, qd) of the span it falls in (for the output of
/// parameterize_trapezoidal, the exact profile: q is quadratic within each span), with qdd the
/// Hermite's second derivative there. Every given knot stays (so the knots at rest, where a plan
/// may be spliced, and the phase boundaries where qdd jumps are kept); a grid time within 1 ns of
/// a given knot is skipped, so times increase strictly. interval = 0 returns the knots
/// unchanged. Throws std::invalid_argument for interval < 0 or not finite, or when the result
/// would have more than max_knots knots.
std::vector<TrajectoryKnot> densify(const std::vector<TrajectoryKnot>& knots, double interval,
                                    std::size_t max_knots = 1000000);

/// [rad/s] max over the knots of ||qd|| (Euclidean, joint space): the least upper bound of
/// ||q_d'(t)|| under INTERP_CUBIC when q is quadratic within every span (the output of
/// parameterize_trapezoidal and densify, and splices of them at knots): q_d' is then linear in
/// each span and its norm convex, so the largest value is at a knot. The planner sends it as
/// reference_trajectory_t.qd_norm_bound, which spares the controller deriving it by sampling
/// (17 samples a span: ~30 ms for 20,000 knots). 0 for no knots.
double velocity_norm_bound(const std::vector<TrajectoryKnot>& knots);

/// [s] time of the last knot (0 for none).
double trajectory_duration(const std::vector<TrajectoryKnot>& knots);

/// The cubic Hermite on (q, qd) through the knots at time t (clamped to the knots' span), the
/// same formula as the controller's INTERP_CUBIC; fills q, qd, qdd.
void sample_cubic(const std::vector<TrajectoryKnot>& knots, double t, Eigen::VectorXd& q,
                  Eigen::VectorXd& qd, Eigen::VectorXd& qdd);

/// [rad] Sum of the Euclidean joint-space lengths of the segments.
double path_length(const std::vector<Eigen::VectorXd>& waypoints);

}  // namespace arm::planner
