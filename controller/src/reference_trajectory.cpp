#include "arm/controller/reference_trajectory.hpp"

#include <algorithm>

namespace arm::controller {

Reference sample_trajectory(const std::vector<TrajectoryKnot>& knots, Interpolation interpolation,
                            double t) {
  Reference ref;
  const TrajectoryKnot& first = knots.front();
  const auto n = first.q.size();
  if (t < first.t) {
    ref.q = first.q;
    ref.qd = first.qd;
    ref.qdd = first.qdd;
    return ref;
  }
  // The segment [k, k+1] holding t: the newest knot at or before t.
  const auto after = std::upper_bound(knots.begin(), knots.end(), t,
                                      [](double x, const TrajectoryKnot& k) { return x < k.t; });
  const auto k = static_cast<std::size_t>(after - knots.begin()) - 1;
  const TrajectoryKnot& a = knots[k];
  if (k + 1 == knots.size()) {
    ref.q = a.q;
    ref.qd = Eigen::VectorXd::Zero(n);
    ref.qdd = Eigen::VectorXd::Zero(n);
    return ref;
  }
  const TrajectoryKnot& b = knots[k + 1];
  const double h = b.t - a.t, s = (t - a.t) / h;
  switch (interpolation) {
    case Interpolation::kHold:
      ref.q = a.q;
      ref.qd = Eigen::VectorXd::Zero(n);
      ref.qdd = Eigen::VectorXd::Zero(n);
      break;
    case Interpolation::kLinear:
      ref.q = a.q + s * (b.q - a.q);
      ref.qd = (b.q - a.q) / h;
      ref.qdd = Eigen::VectorXd::Zero(n);
      break;
    case Interpolation::kCubic: {
      // Hermite basis on s in [0, 1], velocities scaled by h.
      const double s2 = s * s, s3 = s2 * s;
      ref.q = (2 * s3 - 3 * s2 + 1) * a.q + (s3 - 2 * s2 + s) * h * a.qd +
              (-2 * s3 + 3 * s2) * b.q + (s3 - s2) * h * b.qd;
      ref.qd = ((6 * s2 - 6 * s) * a.q + (3 * s2 - 4 * s + 1) * h * a.qd + (-6 * s2 + 6 * s) * b.q +
                (3 * s2 - 2 * s) * h * b.qd) /
               h;
      ref.qdd = ((12 * s - 6) * a.q + (6 * s - 4) * h * a.qd + (-12 * s + 6) * b.q +
                 (6 * s - 2) * h * b.qd) /
                (h * h);
      break;
    }
    case Interpolation::kQuintic: {
      // q(s) = sum c_i s^i with p, p', p'' matched at s = 0 and 1 (derivatives in s).
      const Eigen::VectorXd d = b.q - a.q, v0 = h * a.qd, v1 = h * b.qd, a0 = h * h * a.qdd,
                            a1 = h * h * b.qdd;
      const Eigen::VectorXd c3 = 10 * d - 6 * v0 - 4 * v1 - 1.5 * a0 + 0.5 * a1;
      const Eigen::VectorXd c4 = -15 * d + 8 * v0 + 7 * v1 + 1.5 * a0 - a1;
      const Eigen::VectorXd c5 = 6 * d - 3 * v0 - 3 * v1 - 0.5 * a0 + 0.5 * a1;
      const double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
      ref.q = a.q + s * v0 + 0.5 * s2 * a0 + s3 * c3 + s4 * c4 + s5 * c5;
      ref.qd = (v0 + s * a0 + 3 * s2 * c3 + 4 * s3 * c4 + 5 * s4 * c5) / h;
      ref.qdd = (a0 + 6 * s * c3 + 12 * s2 * c4 + 20 * s3 * c5) / (h * h);
      break;
    }
  }
  return ref;
}

double trajectory_speed_bound(const std::vector<TrajectoryKnot>& knots,
                              Interpolation interpolation) {
  double bound = 0.0;
  if (interpolation == Interpolation::kHold) return 0.0;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    if (interpolation == Interpolation::kLinear) {
      bound = std::max(bound, (knots[k + 1].q - knots[k].q).norm() / (knots[k + 1].t - knots[k].t));
      continue;
    }
    for (int i = 0; i <= 16; ++i) {
      const double t = knots[k].t + (knots[k + 1].t - knots[k].t) * i / 16.0;
      bound = std::max(bound, sample_trajectory(knots, interpolation, t).qd.norm());
    }
  }
  return bound;
}

}  // namespace arm::controller
