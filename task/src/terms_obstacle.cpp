// Obstacle potentials for one point of the arm and one obstacle: Koditschek (1987)'s Newtonian
// inverse-square potential (sec. 4.1.1) and Khatib's FIRAS potential (Khatib 1986,
// "Real-time obstacle avoidance for manipulators and mobile robots", IJRR 5(1), the FIRAS function:
// U = eta/2 (1/rho - 1/rho0)^2 for rho <= rho0, else 0).
#include <algorithm>

#include "terms.hpp"

namespace arm::task::detail {

// eps = weight / (|y - c|^2 + a^2), an isolated global maximum at the centroid c
// (Koditschek (1987), sec. 4.1.1); D_y = -2 weight (y - c) / (|y - c|^2 + a^2)^2. a = 0 is the pure
// inverse square, infinite at c.
double newton(const Term& term, const Obstacle& obstacle, const Eigen::Vector3d& y,
              Eigen::Vector3d& grad) {
  const double a = term.params[1];
  const Eigen::Vector3d d = y - obstacle.pose.translation();
  const double den = d.squaredNorm() + a * a;
  const double value = term.weight / den;
  grad = (-2.0 * value / den) * d;
  return value;
}

// rho = max(clearance, rho_min), clearance = surface distance - radius (the control sphere's
// surface to the obstacle's surface); eps = weight/2 (1/rho - 1/rho0)^2 for rho < rho0, else 0.
// D_y = -weight (1/rho - 1/rho0) / rho^2 * n with n the obstacle's outward normal, zero where
// rho is clamped at rho_min (the potential is flat there, its maximum weight/2 (1/rho_min -
// 1/rho0)^2). The potential is C^1 at rho0.
double firas(const Term& term, const SurfaceDistance& distance, double radius,
             Eigen::Vector3d& grad) {
  const double rho0 = term.params[1];
  const double rho_min = term.params[2];
  const double clearance = distance.distance - radius;
  if (clearance >= rho0) {
    grad.setZero();
    return 0.0;
  }
  const double rho = std::max(clearance, rho_min);
  const double excess = 1.0 / rho - 1.0 / rho0;
  if (clearance > rho_min) {
    grad = (-term.weight * excess / (rho * rho)) * distance.gradient;
  } else {
    grad.setZero();
  }
  return 0.5 * term.weight * excess * excess;
}

}  // namespace arm::task::detail
