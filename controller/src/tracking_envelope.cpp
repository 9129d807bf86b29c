// Theorem 2 (sec. 1.2) and Theorem 4 with Proposition 5 (sec. 5.1), derived.
//
// Error coordinates of eq. 28: e1 = q - q_r, e2 = q' (the law never sees q_r'), and with eq. 27
// the closed loop is e1' = e2 - q_r', M e2' = -w^2 e1 - 2 w zeta e2 - B e2 (gravity cancelled).
// Proposition 5's v = 1/2 e^T P(q) e, P = [[g w^2 I, w zeta I], [w zeta I, g M(q)]] (g = gamma_0).
// Along the undisturbed motion (q_r' = 0), with Corollary 3 (e2^T (M'/2 - B) e2 = 0):
//   v' = -w zeta e^T [[w^2 M^-1, w zeta M^-1], [w zeta M^-1, g I]] e
//        - w zeta [(g - 1) |e2|^2 + e1^T M^-1 B e2].
// The bracket is >= 0 on the domain when g > 1 + mu_hat beta / nu_M: by Lemma 2 with k = M^-1 e1,
// |e1^T M^-1 B(q, e2) e2| <= mu_hat |k| |e2|^2 <= mu_hat (beta / nu_M) |e2|^2. The block matrix
// is D [[w^2 I, w zeta I], [w zeta I, g M]] D with D = diag(M^-1/2, M^-1/2), >= D (Q (x) I) D with
// Q = [[w^2, w zeta], [w zeta, g nu_M]], positive definite when g nu_M > zeta^2; |D e|^2 >=
// |e|^2 / mu_M. Hence alpha_3 = w zeta nu(Q) / mu_M. P itself is positive definite when
// g^2 nu_M > zeta^2, i.e. g > zeta / sqrt(nu_M), and lies between P_check (x) I and P_hat (x) I,
// P_check = [[g w^2, w zeta], [w zeta, g nu_M]], P_hat the same with mu_M: alpha_1 = nu(P_check)/2,
// alpha_2 = mu(P_hat)/2. The disturbance d = (-q_r', 0) enters through D_e v d = -(g w^2 e1 +
// w zeta e2)^T q_r', bounded by delta_0 w sqrt(g^2 w^2 + zeta^2) |e| = alpha_4 |e| (as printed).
// Theorem 2's differential inequality: v' <= -(alpha_3/alpha_2) v + (alpha_4/sqrt(alpha_1))
// sqrt(v); with w = sqrt(v), w' <= -(rho/2) w + alpha_4 / (2 sqrt(alpha_1)), so
// |e(t)| <= exp(-rho t / 2) sqrt(alpha_2/alpha_1) |e0| + alpha_2 alpha_4 / (alpha_1 alpha_3).
#include "arm/controller/tracking_envelope.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "arm/model/dynamics.hpp"

namespace arm::controller {

namespace {

// Eigenvalues of the symmetric 2x2 [[a, b], [b, c]], smallest first.
std::pair<double, double> eig2(double a, double b, double c) {
  const double mean = 0.5 * (a + c);
  const double r = std::hypot(0.5 * (a - c), b);
  return {mean - r, mean + r};
}

}  // namespace

double Envelope::at(double t) const { return std::exp(-decay_rate * t) * chi + ultimate; }

Envelope theorem2_envelope(const QuadraticBounds& b, double x0_norm) {
  Envelope e;
  e.decay_rate = b.alpha3 / (2.0 * b.alpha2);
  e.chi = std::sqrt(b.alpha2 / b.alpha1) * x0_norm;
  e.ultimate = b.alpha2 * b.alpha4 / (b.alpha1 * b.alpha3);
  return e;
}

ArmBounds sampled_arm_bounds(const model::Model& model, int samples, double margin) {
  if (!(margin >= 0.0)) throw model::ModelError("sampled_arm_bounds: the margin must be >= 0");
  const model::InertiaBounds ib = model::sample_inertia_bounds(model, samples, 1);
  ArmBounds out;
  out.nu_M = ib.smallest / (1.0 + margin);
  out.mu_M = ib.largest * (1.0 + margin);
  out.mu_hat = sample_coriolis_bound(model, samples, 2) * (1.0 + margin);
  out.margin = margin;
  out.samples = samples;
  return out;
}

std::string ArmBounds::describe() const {
  return fmt::format(
      "nu_M = {:.4g}, mu_M = {:.4g}, mu_hat = {:.4g} kg m^2 sampled at {} configurations with a "
      "{:g} % safety margin",
      nu_M, mu_M, mu_hat, samples, 100.0 * margin);
}

double sample_coriolis_bound(const model::Model& model, int samples, std::uint64_t seed) {
  if (samples < 1) throw model::ModelError("sample_coriolis_bound needs at least one sample");
  constexpr int kDirections = 16;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  model::Data data(model);
  const int n = model.dof();
  Eigen::VectorXd q(n), u(n);
  double largest = 0.0;
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < n; ++i) {
      const model::Joint& j = model.bodies[static_cast<std::size_t>(i)].joint;
      q[i] = std::uniform_real_distribution<double>(std::max(j.lower, -std::numbers::pi),
                                                    std::min(j.upper, std::numbers::pi))(rng);
    }
    for (int d = 0; d < kDirections; ++d) {
      for (int i = 0; i < n; ++i) u[i] = normal(rng);
      u.normalize();
      largest = std::max(largest, model::coriolis(model, data, q, u).norm());
    }
  }
  return largest;
}

TrackingEnvelope theorem4_envelope(const TrackingProblem& p, double e0_norm) {
  TrackingEnvelope out;
  auto fail = [&](std::string why) {
    out.valid = false;
    out.reason = std::move(why);
    return out;
  };
  if (!(p.omega > 0.0) || !(p.zeta > 0.0))
    return fail(
        fmt::format("w = {} and zeta = {} must be > 0 (kp = w^2, kd = 2 w zeta)", p.omega, p.zeta));
  if (!(p.nu_M > 0.0) || !(p.mu_M >= p.nu_M))
    return fail(fmt::format("inertia bounds need 0 < nu_M <= mu_M, got {} and {}", p.nu_M, p.mu_M));
  if (!(p.mu_hat >= 0.0) || !(p.domain_radius > 0.0) || !(p.delta0 >= 0.0) || !(e0_norm >= 0.0))
    return fail("mu_hat, delta_0 and |e(0)| must be >= 0 and the domain radius > 0");
  if (e0_norm > p.domain_radius)
    return fail(fmt::format("|e(0)| = {:.4g} is outside the domain (radius {:.4g})", e0_norm,
                            p.domain_radius));
  const double w = p.omega, z = p.zeta;
  // eq. 26, derived (see the header): P > 0, Q > 0, and the Coriolis term dominated.
  out.gamma0_min =
      std::max({z / std::sqrt(p.nu_M), z * z / p.nu_M, 1.0 + p.mu_hat * p.domain_radius / p.nu_M});
  // gamma_0 is free above the bound (the law does not depend on it): scan upwards for the
  // smallest peak chi + beta. Geometric steps; the first is strictly above the bound.
  double best = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 400; ++k) {
    const double g = out.gamma0_min * std::pow(1.02, k);
    QuadraticBounds b;
    b.alpha1 = 0.5 * eig2(g * w * w, w * z, g * p.nu_M).first;         // nu(P_check) / 2
    b.alpha2 = 0.5 * eig2(g * w * w, w * z, g * p.mu_M).second;        // mu(P_hat) / 2
    b.alpha3 = w * z * eig2(w * w, w * z, g * p.nu_M).first / p.mu_M;  // w zeta nu(Q) / mu_M
    b.alpha4 = p.delta0 * w * std::sqrt(g * g * w * w + z * z);
    if (!(b.alpha1 > 0.0) || !(b.alpha3 > 0.0)) continue;
    const Envelope env = theorem2_envelope(b, e0_norm);
    if (env.chi + env.ultimate < best) {
      best = env.chi + env.ultimate;
      out.gamma0 = g;
      out.bounds = b;
      out.envelope = env;
    }
  }
  if (!std::isfinite(best)) return fail("no admissible gamma_0 gives positive alpha_1, alpha_3");
  if (best > p.domain_radius)
    return fail(fmt::format(
        "the envelope's peak chi + beta = {:.4g} leaves the domain (radius {:.4g}), where the "
        "Lyapunov function of Proposition 5 is not proven: no certificate",
        best, p.domain_radius));
  out.valid = true;
  return out;
}

}  // namespace arm::controller
