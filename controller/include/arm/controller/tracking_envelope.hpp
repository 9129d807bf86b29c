// Koditschek (1987)'s tracking bounds as pure functions: Theorem 2's envelope for a disturbed
// system with a quadratic Lyapunov function (sec. 1.2), and its use in Theorem 4 (sec. 5.1.2) for
// the high-gain PD tracking law of eq. 27 with Proposition 5's Lyapunov function and gamma_0 chosen
// by eq. 26. No bus, no plant: a robot model, gains and a reference speed bound in, numbers out.
//
// Where the scan is garbled the constants are derived here (tracking_envelope.cpp says how):
//  - Theorem 2's chi is printed alpha_2 / sqrt(alpha_1) |x(t0)|^2; the proof gives
//    sqrt(alpha_2 / alpha_1) |x(t0)| (v(0) <= alpha_2 |x0|^2, |x| <= sqrt(v / alpha_1)).
//  - the last entry of eq. 26 is printed mu_M^2 beta / nu_M + 1; the proof needs
//    (gamma_0 - 1) |e2|^2 + e1^T M^-1 B e2 >= 0 on the domain, i.e. gamma_0 > 1 + mu_hat beta /
//    nu_M with mu_hat the Coriolis constant of eq. 25 (Lemma 2).
//  - Proposition 5's V carries a factor 1/2, so alpha_1 = nu(P_check) / 2 and alpha_2 =
//    mu(P_hat) / 2 (the print drops the halves; the ratios the envelope uses do not change).
#pragma once

#include <cstdint>
#include <string>

#include "arm/model/model.hpp"

namespace arm::controller {

/// The constants of eq. 1 (alpha_1 |x|^2 <= v <= alpha_2 |x|^2, v' <= -alpha_3 |x|^2 undisturbed)
/// and Theorem 2's alpha_4 (|D_x v d| <= alpha_4 |x|).
struct QuadraticBounds {
  double alpha1 = 0.0, alpha2 = 0.0, alpha3 = 0.0, alpha4 = 0.0;
};

/// Theorem 2: |x(t)| <= exp(-rho t / 2) chi + beta, rho = alpha_3 / alpha_2,
/// chi = sqrt(alpha_2 / alpha_1) |x(t0)|, beta = alpha_2 alpha_4 / (alpha_1 alpha_3).
struct Envelope {
  double decay_rate = 0.0;  ///< [1/s] rho / 2 = alpha_3 / (2 alpha_2)
  double chi = 0.0;         ///< [error units] transient amplitude
  double ultimate = 0.0;    ///< [error units] beta, the limit as t grows
  /// The bound at time t after t0.
  [[nodiscard]] double at(double t) const;
};
Envelope theorem2_envelope(const QuadraticBounds& bounds, double x0_norm);

/// eq. 25 (Lemma 2): the smallest sampled mu_hat with |k^T B(q, q') q'| <= mu_hat |k| |q'|^2,
/// i.e. the largest |B(q, u) u| over sampled q in the joint range and unit u [kg m^2]. Sampled
/// (reproducible random draws): an estimate from below of the supremum; `samples` configurations,
/// 16 directions each.
double sample_coriolis_bound(const model::Model& model, int samples, std::uint64_t seed);

/// nu_M, mu_M (model::sample_inertia_bounds) and mu_hat (sample_coriolis_bound) from reproducible
/// random samples inside the joint range, with a safety margin: a sample finds the extremes from
/// inside (mu_M and mu_hat too small, nu_M too large), so the bounds Theorem 4 uses are
///   nu_M = sampled / (1 + margin),  mu_M = sampled x (1 + margin),  mu_hat = sampled x (1 +
///   margin).
/// kSampledBoundMargin = 0.5 is the default: on the shipped robots 500 samples come within 1 % of
/// the extremes of nu_M and mu_M over 20,000 samples, and within 17 % of mu_hat's (the PUMA; 9 %
/// on the Panda), which peaks more narrowly; half again is about three times the largest gap
/// (tests/controller/tracking_envelope_test.cpp checks the margined bounds enclose the 20,000-
/// sample extremes on every shipped robot). A larger margin only widens the envelope (a weaker
/// but still true claim); it is a margin, not a bound by construction.
inline constexpr double kSampledBoundMargin = 0.5;
inline constexpr int kSampledBoundSamples = 500;
struct ArmBounds {
  double nu_M = 0.0;    ///< [kg m^2] lower bound used (margin applied)
  double mu_M = 0.0;    ///< [kg m^2] upper bound used (margin applied)
  double mu_hat = 0.0;  ///< [kg m^2] upper bound used (margin applied)
  double margin = 0.0;  ///< [-] the margin applied
  int samples = 0;      ///< configurations sampled
  /// "nu_M, mu_M, mu_hat sampled at 500 configurations, 50 % margin" (for report texts)
  [[nodiscard]] std::string describe() const;
};
ArmBounds sampled_arm_bounds(const model::Model& model, int samples = kSampledBoundSamples,
                             double margin = kSampledBoundMargin);

/// Theorem 4's data: the law tau = k(q) + w^2 (q_r - q) - 2 w zeta q' (eq. 27), the arm's bounds
/// over the domain, the domain radius and the reference speed bound.
struct TrackingProblem {
  double omega = 0.0;          ///< w, with kp = w^2 [N m/rad]
  double zeta = 0.0;           ///< zeta, with kd = 2 w zeta [N m s/rad]
  double nu_M = 0.0;           ///< [kg m^2] smallest eigenvalue of M over the domain
  double mu_M = 0.0;           ///< [kg m^2] largest
  double mu_hat = 0.0;         ///< [kg m^2] eq. 25's Coriolis constant (0 on a 1-DOF arm)
  double domain_radius = 0.0;  ///< beta of eq. 26: sup |e| over the domain B [rad, rad/s stacked]
  double delta0 = 0.0;         ///< [rad/s] bound on |q_r'|
};

struct TrackingEnvelope {
  bool valid = false;       ///< the hypotheses hold and the envelope stays inside the domain
  std::string reason;       ///< why not (empty when valid)
  double gamma0 = 0.0;      ///< chosen by eq. 26 (the smallest peak bound among admissible values)
  double gamma0_min = 0.0;  ///< the right-hand side of eq. 26
  QuadraticBounds bounds;
  Envelope envelope;  ///< of e = (q - q_r, q'), rad and rad/s stacked into one Euclidean norm
};

/// Theorem 4 with Proposition 5: picks gamma_0 > the bound of eq. 26 (scanning upwards from it
/// for the smallest chi + beta), computes alpha_1..alpha_4 and the envelope for |e(0)| = e0_norm.
/// Not valid (with the reason) when a hypothesis fails: non-positive gains or bounds, or an
/// envelope that leaves the domain (chi + beta > domain_radius), where the proof does not hold.
TrackingEnvelope theorem4_envelope(const TrackingProblem& problem, double e0_norm);

}  // namespace arm::controller
