// Sec. 2.2.2: the quadratic Lyapunov function of the 1-DOF arm M th'' = u under PD (eq. 3,
// u = -w^2 e1 - 2 zeta w e2), disturbed as e' = A1 e + d with |d| <= delta_0, and the constants
// of eq. 8 that Theorem 2 turns into an envelope. A pure function of numbers.
//
//   A1 = [[0, 1], [-w^2/M, -2 zeta w/M]],  P = [[g w^2, zeta w], [zeta w, g M]],  v = e^T P e / 2,
//   (P A1 + A1^T P) / 2 = -(zeta w / M) Q,  Q = [[w^2, w zeta], [w zeta, M g']],  g = (1 + g')/2.
// P > 0 iff g > zeta / sqrt(M) (eq. 6); Q > 0 iff g' > zeta^2 / M (eq. 7). Then v' <=
// -(zeta w / M) nu_Q |e|^2 + mu_P delta_0 |e|, so alpha_3 = zeta w nu_Q / M, alpha_4 = delta_0
// mu_P. Derived where the scan differs: v carries the factor 1/2, so alpha_1 = nu_P / 2 and alpha_2
// = mu_P / 2 (printed without the halves; beta does not change, rho doubles); and eq. 8's alpha_3
// is printed zeta w^2 / (2M) ((g' M + w) - sqrt((g' M - w^2)^2 + w^2 zeta^2)), which is not the
// eigenvalue of Q: nu_Q = ((w^2 + g' M) - sqrt((g' M - w^2)^2 + 4 w^2 zeta^2)) / 2.
#pragma once

#include <Eigen/Core>
#include <string>

#include "arm/controller/tracking_envelope.hpp"

namespace arm::controller {

struct PendulumPdBound {
  bool valid = false;   ///< eqs. 6 and 7 hold
  std::string reason;   ///< which does not
  double gamma0 = 0.0;  ///< g
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d Q = Eigen::Matrix2d::Zero();
  double nu_P = 0.0, mu_P = 0.0, nu_Q = 0.0;  ///< eigenvalues by the closed forms of eq. 8
  QuadraticBounds bounds;                     ///< alpha_1..alpha_4 for |d| <= delta_0
};

/// For inertia M [kg m^2], gains w (kp = w^2 [N m/rad]), zeta (kd = 2 zeta w [N m s/rad]), the
/// free constant gamma_0 and the disturbance bound delta_0 on |d| [rad/s^2, in e' = A1 e + d].
PendulumPdBound pendulum_pd_bound(double M, double omega, double zeta, double gamma0,
                                  double delta0);

/// The gamma_0 above eqs. 6 and 7 that gives the smallest peak chi + beta of Theorem 2's envelope
/// for |e(0)| = e0_norm (a geometric scan upwards from the bound; the law does not depend on it).
PendulumPdBound best_pendulum_pd_bound(double M, double omega, double zeta, double delta0,
                                       double e0_norm);

}  // namespace arm::controller
