#include "arm/planner/time_parameterization.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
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

std::vector<TrajectoryKnot> densify(const std::vector<TrajectoryKnot>& knots, double interval,
                                    std::size_t max_knots) {
  if (!(interval >= 0.0) || !std::isfinite(interval)) {
    throw std::invalid_argument(
        fmt::format("knot interval must be a finite number of seconds >= 0, got {}", interval));
  }
  if (interval == 0.0 || knots.size() < 2) return knots;
  const double span = knots.back().t - knots.front().t;
  const double grid = std::floor(knots.back().t / interval);
  if (grid + static_cast<double>(knots.size()) > static_cast<double>(max_knots)) {
    throw std::invalid_argument(fmt::format("knot interval {} s over {} s gives more than {} knots",
                                            interval, span, max_knots));
  }
  std::vector<TrajectoryKnot> out;
  out.reserve(knots.size() + static_cast<std::size_t>(grid));
  // Walk the grid once along the spans: O(knots + grid points).
  auto k = static_cast<std::int64_t>(std::max(1.0, std::ceil(knots.front().t / interval)));
  for (std::size_t j = 0; j + 1 < knots.size(); ++j) {
    const TrajectoryKnot& a = knots[j];
    const TrajectoryKnot& b = knots[j + 1];
    out.push_back(a);
    const double h = b.t - a.t;
    for (;; ++k) {
      const double t = static_cast<double>(k) * interval;
      if (t >= b.t) break;
      if (t <= a.t + kMinPhase || t >= b.t - kMinPhase) continue;
      // The cubic Hermite of sample_cubic, in this span.
      const double s = (t - a.t) / h, s2 = s * s, s3 = s2 * s;
      TrajectoryKnot knot;
      knot.t = t;
      knot.q = (2 * s3 - 3 * s2 + 1) * a.q + (s3 - 2 * s2 + s) * h * a.qd +
               (-2 * s3 + 3 * s2) * b.q + (s3 - s2) * h * b.qd;
      knot.qd = ((6 * s2 - 6 * s) * a.q + (3 * s2 - 4 * s + 1) * h * a.qd +
                 (-6 * s2 + 6 * s) * b.q + (3 * s2 - 2 * s) * h * b.qd) /
                h;
      knot.qdd = ((12 * s - 6) * a.q + (6 * s - 4) * h * a.qd + (-12 * s + 6) * b.q +
                  (6 * s - 2) * h * b.qd) /
                 (h * h);
      out.push_back(std::move(knot));
    }
  }
  out.push_back(knots.back());
  return out;
}

double velocity_norm_bound(const std::vector<TrajectoryKnot>& knots) {
  double bound = 0.0;
  for (const auto& k : knots) bound = std::max(bound, k.qd.norm());
  return bound;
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
