// Sec. 2.2.2, eqs. 6-8 (derivation in the header).
#include "arm/controller/pendulum_pd_bound.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace arm::controller {

PendulumPdBound pendulum_pd_bound(double M, double omega, double zeta, double gamma0,
                                  double delta0) {
  PendulumPdBound out;
  out.gamma0 = gamma0;
  if (!(M > 0.0) || !(omega > 0.0) || !(zeta > 0.0) || !(delta0 >= 0.0)) {
    out.reason = fmt::format("need M, w, zeta > 0 and delta_0 >= 0 (got {}, {}, {}, {})", M, omega,
                             zeta, delta0);
    return out;
  }
  const double w = omega, z = zeta, g = gamma0, gp = 2.0 * gamma0 - 1.0;  // g = (1 + g') / 2
  out.P << g * w * w, z * w, z * w, g * M;
  out.Q << w * w, w * z, w * z, M * gp;
  if (!(g > z / std::sqrt(M))) {
    out.reason = fmt::format("eq. 6 fails: gamma_0 = {:.4g} must exceed zeta / sqrt(M) = {:.4g}", g,
                             z / std::sqrt(M));
    return out;
  }
  if (!(gp > z * z / M)) {
    out.reason = fmt::format(
        "eq. 7 fails: gamma_0' = 2 gamma_0 - 1 = {:.4g} must exceed "
        "zeta^2 / M = {:.4g}",
        gp, z * z / M);
    return out;
  }
  const double rp = std::sqrt(g * g * (M - w * w) * (M - w * w) + 4.0 * w * w * z * z);
  out.nu_P = 0.5 * (g * (M + w * w) - rp);
  out.mu_P = 0.5 * (g * (M + w * w) + rp);
  out.nu_Q = 0.5 * ((w * w + gp * M) -
                    std::sqrt((gp * M - w * w) * (gp * M - w * w) + 4.0 * w * w * z * z));
  out.bounds.alpha1 = 0.5 * out.nu_P;
  out.bounds.alpha2 = 0.5 * out.mu_P;
  out.bounds.alpha3 = z * w * out.nu_Q / M;
  out.bounds.alpha4 = delta0 * out.mu_P;
  out.valid = true;
  return out;
}

PendulumPdBound best_pendulum_pd_bound(double M, double omega, double zeta, double delta0,
                                       double e0_norm) {
  const double lowest = std::max(zeta / std::sqrt(M), 0.5 * (1.0 + zeta * zeta / M));
  PendulumPdBound best = pendulum_pd_bound(M, omega, zeta, lowest, delta0);  // fails: reason
  double peak = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 400; ++k) {
    const PendulumPdBound b = pendulum_pd_bound(M, omega, zeta, lowest * std::pow(1.02, k), delta0);
    if (!b.valid) continue;
    const Envelope e = theorem2_envelope(b.bounds, e0_norm);
    if (e.chi + e.ultimate < peak) {
      peak = e.chi + e.ultimate;
      best = b;
    }
  }
  return best;
}

}  // namespace arm::controller
