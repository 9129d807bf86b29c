// Task-space terms at the tool point y: Koditschek (1987)'s eq. 19 end-point quadratic, Hogan's
// impedance, Koditschek (1987)'s 4.1.2 curve-tracing shaping function and the Rimon-Koditschek
// navigation function. Formulas and params: messages/objective_term_t.lcm.
#include <Eigen/Geometry>
#include <cmath>

#include "terms.hpp"

namespace arm::task::detail {

bool acts_on_all_points(const Term& term) {
  if (term.kind == TermKind::kObstacleNewton) {
    return term.params.size() <= kNewtonPointsParam || term.params[kNewtonPointsParam] != 0.0;
  }
  if (term.kind == TermKind::kObstacleFiras) {
    return term.params.size() <= kFirasPointsParam || term.params[kFirasPointsParam] != 0.0;
  }
  return false;
}

bool acts_on_tool_point(const Term& term) {
  switch (term.kind) {
    case TermKind::kEndpointQuadratic:
      return term.space == Space::kTask;
    case TermKind::kJointLimit:
      return false;
    default:
      return true;
  }
}

// Koditschek (1987), eq. 19, w = y: eps = weight |y - y_d|^2 (no 1/2, as in Koditschek (1987)), D_y
// = 2 weight (y - y_d).
double endpoint_task(const Term& term, const Objective& objective, const Eigen::Vector3d& y,
                     Eigen::Vector3d& grad) {
  const Eigen::Vector3d e = y - objective.goal_position;
  grad = 2.0 * term.weight * e;
  return term.weight * e.squaredNorm();
}

// Hogan (1985), "Impedance control: an approach to manipulation", ASME J. Dyn. Sys. Meas.
// Control 107: the static part of the impedance, a spring of stiffness K = diag(k) about the
// virtual position y_d: eps = weight/2 (y - y_d)^T K (y - y_d), D_y = weight K (y - y_d).
// The optional damping params[3..5] are dissipative and belong to the law, not to eps.
double impedance(const Term& term, const Objective& objective, const Eigen::Vector3d& y,
                 Eigen::Vector3d& grad) {
  const Eigen::Vector3d e = y - objective.goal_position;
  const Eigen::Vector3d k(term.params[0], term.params[1], term.params[2]);
  grad = term.weight * k.cwiseProduct(e);
  return 0.5 * term.weight * e.dot(k.cwiseProduct(e));
}

namespace {

// p(z) = sum_{k=1..m} a[k-1] z^k and p'(z), by Horner's rule.
void polynomial(const double* a, int m, double z, double& value, double& slope) {
  value = 0.0;
  slope = 0.0;
  for (int k = m; k >= 1; --k) {
    slope = slope * z + k * a[k - 1];
    value = (value + a[k - 1]) * z;
  }
}

}  // namespace

// Koditschek (1987), sec. 4.1.2: w = R_c^T (y - y_d) in the curve frame, the curve
// c(z) = (z, c2(z), c3(z)) with c(0) = 0 (= w_d),
// eps = weight [w1^2 + alpha2 (w2 - c2(w1))^2 + alpha3 (w3 - c3(w1))^2]. Its only critical point is
// w = 0 for alpha2, alpha3 > 0 (w2 = c2(w1), w3 = c3(w1), then w1 = 0), and the fall lines hug c
// more sharply for larger alphas.
double curve_trace(const Term& term, const Objective& objective, const Eigen::Vector3d& y,
                   Eigen::Vector3d& grad) {
  const std::vector<double>& p = term.params;
  const double alpha2 = p[0];
  const double alpha3 = p[1];
  const Eigen::Matrix3d rc =
      Eigen::Quaterniond(p[2], p[3], p[4], p[5]).normalized().toRotationMatrix();
  const int m = static_cast<int>(p[6]);
  const Eigen::Vector3d w = rc.transpose() * (y - objective.goal_position);
  double c2 = 0.0;
  double dc2 = 0.0;
  double c3 = 0.0;
  double dc3 = 0.0;
  polynomial(p.data() + 7, m, w[0], c2, dc2);
  polynomial(p.data() + 7 + m, m, w[0], c3, dc3);
  const double e2 = w[1] - c2;
  const double e3 = w[2] - c3;
  const Eigen::Vector3d dw(2.0 * (w[0] - alpha2 * e2 * dc2 - alpha3 * e3 * dc3), 2.0 * alpha2 * e2,
                           2.0 * alpha3 * e3);
  grad = term.weight * (rc * dw);
  return term.weight * (w[0] * w[0] + alpha2 * e2 * e2 + alpha3 * e3 * e3);
}

// Rimon and Koditschek (1992), "Exact robot navigation using artificial potential functions",
// IEEE Trans. Robotics and Automation 8(5), the sphere-world construction: gamma = |y - y_d|^2,
// beta = beta_0 prod_j beta_j, beta_0 = r0^2 - |y - c0|^2, beta_j = |y - c_j|^2 - r_j^2,
// phi = gamma / (gamma^kappa + beta)^(1/kappa). phi = 0 at the goal, -> 1 on the free space's
// boundary. Outside the free space (some beta_i <= 0) phi is not defined; there we return its
// boundary value 1 with zero gradient, so a controller that strays never sees NaN.
// Lengths are in units of the workspace radius r0 (gamma / r0^2, beta_i / r0^2): scaling gamma
// and beta by constants adds constants to kappa log gamma - log beta, whose critical points are
// phi's, so the topology (and the kappa check_navigation finds) is unchanged, but phi no longer
// depends on the unit of length. In metres, a product of M + 1 small beta_i makes phi flat to
// 1 - 1e-4 over most of the workspace (gradients ~1e-3 of the weight per metre), which a damped
// arm crosses too slowly to use; in units of r0 the far-field gradient grows by r0^(-2M) and the
// stiffness at the goal falls (with kappa = 2 on the 2-link arm's three-sphere world of the stall
// test: 16x and 4x). Gradient: with s = gamma^kappa + beta, D phi = s^(-1/k) D gamma - (gamma / k)
// s^(-1/k-1) D s, D s = k gamma^(k-1) D gamma + D beta, D beta = beta sum_i D beta_i / beta_i.
double navigation(const Term& term, const Objective& objective, const Eigen::Vector3d& y,
                  Eigen::Vector3d& grad) {
  const double kappa = term.params[0];
  const double r0 = term.params[1];
  const double unit = 1.0 / (r0 * r0);  // [1/m^2]
  const Eigen::Vector3d c0(term.params[2], term.params[3], term.params[4]);
  const Eigen::Vector3d e = y - objective.goal_position;
  const double gamma = unit * e.squaredNorm();
  const Eigen::Vector3d dgamma = 2.0 * unit * e;
  const double b0 = r0 * r0 - (y - c0).squaredNorm();
  if (!(b0 > 0.0)) {
    grad.setZero();
    return term.weight;
  }
  double beta = unit * b0;
  Eigen::Vector3d dlog_beta = -2.0 * (y - c0) / b0;
  for (const Obstacle& o : objective.obstacles) {
    const double r = bounding_radius(o);
    const Eigen::Vector3d d = y - o.pose.translation();
    const double bj = d.squaredNorm() - r * r;
    if (!(bj > 0.0)) {
      grad.setZero();
      return term.weight;
    }
    beta *= unit * bj;
    dlog_beta += 2.0 * d / bj;
  }
  const double gk1 = std::pow(gamma, kappa - 1.0);  // pow(0, 0) = 1 for kappa = 1
  const double s = gk1 * gamma + beta;
  const double s_root = std::pow(s, -1.0 / kappa);
  const Eigen::Vector3d ds = kappa * gk1 * dgamma + beta * dlog_beta;
  grad = term.weight * (s_root * dgamma - (gamma / kappa) * s_root / s * ds);
  return term.weight * gamma * s_root;
}

}  // namespace arm::task::detail
