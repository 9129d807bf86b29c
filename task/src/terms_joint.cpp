// Joint-space terms: Koditschek (1987)'s eq. 19 with w = q, and a joint-limit barrier (Khatib's
// FIRAS form, IJRR 1986, applied to the distance of each joint from its nearer limit).
#include <algorithm>
#include <cmath>

#include "terms.hpp"

namespace arm::task::detail {

// eps = weight |q - q_goal|^2, D_q = 2 weight (q - q_goal).
double endpoint_joint(const Term& term, const Objective& objective, const Eigen::VectorXd& q,
                      Eigen::VectorXd& grad) {
  double value = 0.0;
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    const double e = q[i] - objective.q_goal[i];
    value += e * e;
    grad[i] += 2.0 * term.weight * e;
  }
  return term.weight * value;
}

// s_i = max(min(q_i - lower_i, upper_i - q_i), s_min); eps = sum over s_i < s0 of
// weight/2 (1/s_i - 1/s0)^2. Joints with an infinite limit on the nearer side are skipped.
double joint_limit(const Term& term, const model::Model& model, const Eigen::VectorXd& q,
                   Eigen::VectorXd& grad) {
  const double s0 = term.params[0];
  const double s_min = term.params[1];
  double value = 0.0;
  for (int i = 0; i < model.dof(); ++i) {
    const model::Joint& j = model.bodies[static_cast<std::size_t>(i)].joint;
    const double to_lower = q[i] - j.lower;
    const double to_upper = j.upper - q[i];
    const bool lower_nearer = to_lower <= to_upper;
    const double d = lower_nearer ? to_lower : to_upper;  // ds/dq = +1 (lower) or -1 (upper)
    if (!std::isfinite(d) || d >= s0) continue;
    const double s = std::max(d, s_min);
    const double excess = 1.0 / s - 1.0 / s0;
    value += 0.5 * term.weight * excess * excess;
    if (d > s_min) {
      const double dv_ds = -term.weight * excess / (s * s);
      grad[i] += lower_nearer ? dv_ds : -dv_ds;
    }
  }
  return value;
}

}  // namespace arm::task::detail
