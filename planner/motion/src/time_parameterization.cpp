#include "arm/planner/time_parameterization.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace arm::planner {
namespace {

// Phases shorter than this are dropped so that knot times increase strictly.
constexpr double kMinPhase = 1e-9;  // [s]

void check_limits(const Eigen::VectorXd& limits, Eigen::Index n, const char* what) {
  if (limits.size() != n) {
    throw std::invalid_argument(
        fmt::format("{} limits have {} entries for {} joints", what, limits.size(), n));
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(std::isfinite(limits[i]) && limits[i] > 0.0)) {
      throw std::invalid_argument(
          fmt::format("{} limit of joint {} must be finite and > 0, got {}", what, i, limits[i]));
    }
  }
}

}  // namespace

std::vector<TrajectoryKnot> parameterize_trapezoidal(const std::vector<Eigen::VectorXd>& waypoints,
                                                     const Eigen::VectorXd& velocity_limits,
                                                     const Eigen::VectorXd& acceleration_limits) {
  if (waypoints.empty()) throw std::invalid_argument("time parameterization of an empty path");
  const Eigen::Index n = waypoints.front().size();
  check_limits(velocity_limits, n, "velocity");
  check_limits(acceleration_limits, n, "acceleration");
  for (std::size_t k = 0; k < waypoints.size(); ++k) {
    if (waypoints[k].size() != n || !waypoints[k].allFinite()) {
      throw std::invalid_argument(
          fmt::format("waypoint {} must have {} finite joint values", k, n));
    }
  }
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  std::vector<TrajectoryKnot> knots;
  knots.push_back({0.0, waypoints.front(), zero, zero});
  double t = 0.0;
  for (std::size_t k = 1; k < waypoints.size(); ++k) {
    const Eigen::VectorXd q0 = knots.back().q;  // a copy: push_back below reallocates
    const Eigen::VectorXd delta = waypoints[k] - q0;
    // Path parameter s in [0, 1], q = q0 + s delta: the largest feasible s' and s''.
    double v = std::numeric_limits<double>::infinity();
    double a = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d = std::abs(delta[i]);
      if (d == 0.0) continue;
      v = std::min(v, velocity_limits[i] / d);
      a = std::min(a, acceleration_limits[i] / d);
    }
    if (!std::isfinite(v)) continue;  // repeated waypoint
    // Accelerate at a, cruise at v if it is reached, decelerate at a; s(t) is quadratic in each
    // phase. t_a: time to reach the peak speed; s_a: distance covered meanwhile.
    double peak = v;
    double t_a = v / a;
    double s_a = 0.5 * v * t_a;
    if (2.0 * s_a >= 1.0) {  // triangle: the speed limit is not reached
      t_a = std::sqrt(1.0 / a);
      peak = a * t_a;
      s_a = 0.5;
    }
    double t_c = (1.0 - 2.0 * s_a) / peak;
    knots.back().qdd = a * delta;
    knots.push_back({t + t_a, q0 + s_a * delta, peak * delta, zero});
    if (t_c > kMinPhase) {
      knots.push_back({t + t_a + t_c, q0 + (1.0 - s_a) * delta, peak * delta, -a * delta});
    } else {
      t_c = 0.0;
      knots.back().qdd = -a * delta;
    }
    t += 2.0 * t_a + t_c;
    knots.push_back({t, waypoints[k], zero, zero});
  }
  return knots;
}

double trajectory_duration(const std::vector<TrajectoryKnot>& knots) {
  return knots.empty() ? 0.0 : knots.back().t;
}

void sample_cubic(const std::vector<TrajectoryKnot>& knots, double t, Eigen::VectorXd& q,
                  Eigen::VectorXd& qd, Eigen::VectorXd& qdd) {
  if (knots.empty()) throw std::invalid_argument("sampling an empty trajectory");
  if (t <= knots.front().t || knots.size() == 1) {
    q = knots.front().q;
    qd = knots.front().qd;
    qdd = knots.front().qdd;
    return;
  }
  if (t >= knots.back().t) {
    q = knots.back().q;
    qd.setZero(q.size());
    qdd.setZero(q.size());
    return;
  }
  const auto after = std::upper_bound(knots.begin(), knots.end(), t,
                                      [](double x, const TrajectoryKnot& k) { return x < k.t; });
  const TrajectoryKnot& b = *after;
  const TrajectoryKnot& a = *(after - 1);
  const double h = b.t - a.t, s = (t - a.t) / h, s2 = s * s, s3 = s2 * s;
  q = (2 * s3 - 3 * s2 + 1) * a.q + (s3 - 2 * s2 + s) * h * a.qd + (-2 * s3 + 3 * s2) * b.q +
      (s3 - s2) * h * b.qd;
  qd = ((6 * s2 - 6 * s) * a.q + (3 * s2 - 4 * s + 1) * h * a.qd + (-6 * s2 + 6 * s) * b.q +
        (3 * s2 - 2 * s) * h * b.qd) /
       h;
  qdd =
      ((12 * s - 6) * a.q + (6 * s - 4) * h * a.qd + (-12 * s + 6) * b.q + (6 * s - 2) * h * b.qd) /
      (h * h);
}

double path_length(const std::vector<Eigen::VectorXd>& waypoints) {
  double length = 0.0;
  for (std::size_t k = 1; k < waypoints.size(); ++k) {
    length += (waypoints[k] - waypoints[k - 1]).norm();
  }
  return length;
}

}  // namespace arm::planner
