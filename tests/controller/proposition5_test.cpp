// Proposition 5 and Theorem 4 (Koditschek (1987), sec. 5.1.2) for the high-gain PD tracking law
// of eq. 27 (pd_tracking): the inequalities behind the envelope, checked point by point.
//
//   alpha_1 |e|^2 <= v(e) <= alpha_2 |e|^2,   v' <= -alpha_3 |e|^2 (q_r' = 0),
//   |D_e v d| <= alpha_4 |e|  for d = (-q_r', 0), |q_r'| <= delta_0,
//
// with v = 1/2 e^T P(q) e, P = [[g w^2 I, w zeta I], [w zeta I, g M(q)]], e = (q - q_r, q'),
// g = gamma_0, and alpha_1..alpha_4, gamma_0 as theorem4_envelope() (tracking_envelope.cpp)
// computes them. The test builds P itself, takes the torque from the law (law->compute), the
// acceleration q'' from the robot's forward dynamics and M' along q' by a central difference of
// M(q), and evaluates v' = e^T P e' + 1/2 g e2^T M' e2 with e' = (q', q''): nothing of the proof
// (Corollary 3, Lemma 2) is used, so a law that does not produce the error system of eq. 28, or
// constants that do not bound it, fail here.
//
// The domain: q uniform in the joint box (the joint range clamped to [-pi, pi], where the bounds
// are sampled), |e| <= beta = kDomain (eq. 26's beta), e's direction uniform, |e| uniform in
// (0, beta] (a third of the states at |e| = beta, where the Coriolis term of eq. 26 is largest).
// The constants need nu_M <= eig M(q) <= mu_M and eq. 25's mu_hat over the domain; sampled
// estimates approach those from inside, so the test widens them (nu_M x 0.9, mu_M x 1.1, mu_hat
// x 1.1: still valid bounds, and Theorem 4 holds for any valid bounds) and asserts that every
// test state's eigenvalues of M lie inside.
//
// Tolerances: v against alpha_1,2 |e|^2 to 1e-12 relative (a quadratic form in double precision);
// v' against -alpha_3 |e|^2 with a slack of 1e-6 of the largest term of v' (the central
// difference of M over h = 1e-6 rad errs by O(h^2) relative; rounding in the terms of size
// g w^2 |e|^2 is 1e-16 of them); D_e v d exactly (it is linear in d; 1e-9 relative).
//
// Negative controls (in the tests): on the PUMA the same inequalities with the law pd_setpoint
// (the PD of eq. 3 without gravity cancellation, same kp, kd) must fail v' <= -alpha_3 |e|^2
// (gravity adds a term linear in |e|); measured below. Checked by hand once: with alpha_1 in
// tracking_envelope.cpp lacking V's factor 1/2 (the printed constant) the check
// v >= alpha_1 |e|^2 fails at all 2000 states on both arms; with the sign of the spring in
// pd_tracking's compute() flipped (the printed eq. 27) v' <= -alpha_3 |e|^2 fails at 1008 and
// 248 of the 2-link's states and 304 of the PUMA's.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>

#include "../model/test_support.hpp"
#include "arm/controller/registry.hpp"
#include "arm/controller/tracking_envelope.hpp"
#include "arm/model/dynamics.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;

constexpr double kDomain = 1.0;  // [rad, rad/s stacked] eq. 26's beta
constexpr double kDelta0 = 0.1;  // [rad/s] bound on |q_r'| (alpha_4 is linear in it)
constexpr int kStates = 2000;

struct Gains {
  double kp = 0.0, kd = 0.0;  // [N m/rad], [N m s/rad]
};

struct Measured {
  int states = 0;
  int v_lower_violations = 0, v_upper_violations = 0, vdot_violations = 0, dvd_violations = 0;
  double tightest_vdot = std::numeric_limits<double>::infinity();   ///< min v' / (-alpha_3 |e|^2)
  double tightest_lower = std::numeric_limits<double>::infinity();  ///< min v / (alpha_1 |e|^2)
  double tightest_upper = std::numeric_limits<double>::infinity();  ///< min alpha_2 |e|^2 / v
  double tightest_dvd = std::numeric_limits<double>::infinity();    ///< min alpha_4 |e| / |D v d|
  TrackingEnvelope theorem;
};

// The law `law_name` configured with kp, kd (scalars for pd_tracking, per joint otherwise).
std::unique_ptr<ControlLaw> law_for(const std::string& law_name, const model::Model& m,
                                    const Gains& g) {
  auto law = default_registry().create(law_name);
  ControlContext c;
  c.model = m;
  c.robot_model = m;
  const auto n = static_cast<std::size_t>(m.dof());
  const ParameterValues values = law_name == "pd_tracking"
                                     ? ParameterValues{{"kp", {g.kp}}, {"kd", {g.kd}}}
                                     : ParameterValues{{"kp", std::vector<double>(n, g.kp)},
                                                       {"kd", std::vector<double>(n, g.kd)}};
  const ConfigureResult r = law->configure(c, values);
  EXPECT_TRUE(r.ok) << r.reason;
  return law;
}

// `radius`: the states' |e| is at most radius (<= kDomain).
Measured check_inequalities(const model::Model& m, const std::string& law_name, const Gains& gains,
                            std::uint32_t seed, double radius = kDomain) {
  const int n = m.dof();
  const model::InertiaBounds ib = model::sample_inertia_bounds(m, 4000, 3);
  const double nu_m = 0.9 * ib.smallest, mu_m = 1.1 * ib.largest;
  const double mu_hat = 1.1 * sample_coriolis_bound(m, 4000, 5);
  const double w = std::sqrt(gains.kp), zeta = gains.kd / (2.0 * w);
  Measured out;
  // |e(0)| does not enter alpha_1..alpha_4 or gamma_0's admissible range; the envelope may
  // leave the domain (then not valid), but its constants are the ones the proof uses.
  out.theorem = theorem4_envelope({w, zeta, nu_m, mu_m, mu_hat, kDomain, kDelta0}, 0.5 * kDomain);
  const QuadraticBounds& a = out.theorem.bounds;
  const double g = out.theorem.gamma0;
  EXPECT_GT(g, out.theorem.gamma0_min);
  EXPECT_GT(a.alpha1, 0.0);
  EXPECT_GT(a.alpha3, 0.0);

  auto law = law_for(law_name, m, gains);
  model::Data d(m);
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Reference r;
  r.qd = Eigen::VectorXd::Zero(n);
  r.qdd = Eigen::VectorXd::Zero(n);
  bool active = false;
  for (int s = 0; s < kStates; ++s) {
    const Eigen::VectorXd q = model::testing::random_configuration(m, rng);
    Eigen::VectorXd e(2 * n);
    for (int i = 0; i < 2 * n; ++i) e[i] = normal(rng);
    e *= (s % 3 == 0 ? radius : radius * unit(rng)) / e.norm();
    const Eigen::VectorXd e1 = e.head(n), e2 = e.tail(n);
    const Eigen::VectorXd qd = e2;
    r.q = q - e1;
    const JointState x{0.0, q, qd};
    if (!active) {
      law->activate(x, r);
      active = true;
    }
    const Eigen::MatrixXd mass = model::mass_matrix(m, d, q);
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(mass).eigenvalues();
    EXPECT_GE(ev[0], nu_m) << "state " << s << " outside the inertia bounds";
    EXPECT_LE(ev[n - 1], mu_m) << "state " << s << " outside the inertia bounds";
    Eigen::MatrixXd p(2 * n, 2 * n);
    p << g * w * w * Eigen::MatrixXd::Identity(n, n), w * zeta * Eigen::MatrixXd::Identity(n, n),
        w * zeta * Eigen::MatrixXd::Identity(n, n), g * mass;
    const double e_sq = e.squaredNorm();
    const double v = 0.5 * e.dot(p * e);
    // alpha_1 |e|^2 <= v <= alpha_2 |e|^2 at e, and for every e at this q: the extreme
    // eigenvalues of P(q) / 2 (a random e rarely points along them).
    const Eigen::VectorXd pev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(p).eigenvalues();
    if (v < a.alpha1 * e_sq * (1.0 - 1e-12) || 0.5 * pev[0] < a.alpha1 * (1.0 - 1e-12))
      ++out.v_lower_violations;
    if (v > a.alpha2 * e_sq * (1.0 + 1e-12) || 0.5 * pev[2 * n - 1] > a.alpha2 * (1.0 + 1e-12))
      ++out.v_upper_violations;
    out.tightest_lower = std::min(out.tightest_lower, 0.5 * pev[0] / a.alpha1);
    out.tightest_upper = std::min(out.tightest_upper, a.alpha2 / (0.5 * pev[2 * n - 1]));
    // v' along the closed loop with q_r' = 0: e' = (q', q'').
    const Eigen::VectorXd tau = law->compute(x, r);
    const Eigen::VectorXd qdd = model::forward_dynamics(m, d, q, qd, tau);
    const double h = 1e-6 / std::max(qd.norm(), 1e-12);
    const Eigen::MatrixXd m_plus = model::mass_matrix(m, d, q + h * qd);
    const Eigen::MatrixXd m_minus = model::mass_matrix(m, d, q - h * qd);
    const Eigen::MatrixXd m_dot = (m_plus - m_minus) / (2.0 * h);
    Eigen::VectorXd e_dot(2 * n);
    e_dot << qd, qdd;
    const Eigen::VectorXd pe = p * e;
    const double drift = pe.dot(e_dot);
    const double metric = 0.5 * g * e2.dot(m_dot * e2);
    const double v_dot = drift + metric;
    const double scale = std::max({std::abs(drift), std::abs(metric), a.alpha3 * e_sq});
    if (v_dot > -a.alpha3 * e_sq + 1e-6 * scale) ++out.vdot_violations;
    out.tightest_vdot = std::min(out.tightest_vdot, v_dot / (-a.alpha3 * e_sq));
    // |D_e v d| <= alpha_4 |e| for d = (-q_r', 0): a random q_r' and the worst one, both of
    // norm delta_0 (P does not change with d: d moves q_r, not q).
    Eigen::VectorXd qr_dot(n);
    for (int i = 0; i < n; ++i) qr_dot[i] = normal(rng);
    for (const Eigen::VectorXd& dir : {Eigen::VectorXd(qr_dot), Eigen::VectorXd(-pe.head(n))}) {
      Eigen::VectorXd dist = Eigen::VectorXd::Zero(2 * n);
      dist.head(n) = -kDelta0 * dir.normalized();
      const double dvd = std::abs(pe.dot(dist));
      if (dvd > a.alpha4 * e.norm() * (1.0 + 1e-9)) ++out.dvd_violations;
      out.tightest_dvd = std::min(out.tightest_dvd, a.alpha4 * e.norm() / dvd);
    }
    ++out.states;
  }
  std::cout << m.name << ", " << law_name << " (kp " << gains.kp << ", kd " << gains.kd
            << "): nu_M " << nu_m << ", mu_M " << mu_m << ", mu_hat " << mu_hat << ", gamma0 " << g
            << " (eq. 26: > " << out.theorem.gamma0_min << "), alpha " << a.alpha1 << " "
            << a.alpha2 << " " << a.alpha3 << " " << a.alpha4 << "; violations v>=a1 "
            << out.v_lower_violations << ", v<=a2 " << out.v_upper_violations << ", v'<=-a3 "
            << out.vdot_violations << ", |Dvd|<=a4 " << out.dvd_violations << " of " << out.states
            << "; tightest min eig P/2 / a1 " << out.tightest_lower << ", a2 / max eig P/2 "
            << out.tightest_upper << ", v'/(-a3|e|^2) " << out.tightest_vdot << ", a4|e|/|Dvd| "
            << out.tightest_dvd << "\n";
  return out;
}

void expect_all_hold(const Measured& m) {
  EXPECT_EQ(m.v_lower_violations, 0);
  EXPECT_EQ(m.v_upper_violations, 0);
  EXPECT_EQ(m.vdot_violations, 0);
  EXPECT_EQ(m.dvd_violations, 0);
}

// The planar 2-link (gravity in the plane, M(q2) with mu_M / nu_M = 25): two gain sets.
TEST(Proposition5, InequalitiesHoldAtRandomStatesOfTheDomainOnTheTwoLinkArm) {
  const model::Model m = load_shipped("planar_2link").model;
  for (const Gains& g : {Gains{100.0, 20.0}, Gains{4.0, 10.0}}) {
    const Measured r = check_inequalities(m, "pd_tracking", g, 27);
    expect_all_hold(r);
    // Not vacuous: alpha_2 and alpha_4 are attained to 0.1 % (measured 1.000 and 1.0007),
    // alpha_1 to the widening of nu_M (1 / 0.9 = 1.111; measured 1.111), and alpha_3 is within
    // a factor 10 of the smallest -v' / |e|^2 met (measured 4.0 and 5.4: Q (x) I and 1 / mu_M
    // in the proof are conservative).
    EXPECT_LT(r.tightest_lower, 1.15);
    EXPECT_LT(r.tightest_upper, 1.01);
    EXPECT_LT(r.tightest_dvd, 1.01);
    EXPECT_LT(r.tightest_vdot, 10.0);
  }
}

// The PUMA 560 (links only, eq. 15: nu_M = link 6's 3.5e-5 kg m^2 sampled), and the negative
// control: the PD of eq. 3 without gravity cancellation breaks v' <= -alpha_3 |e|^2, because it
// adds -(w zeta e1^T M^-1 k + g e2^T k), linear in e, to v'. Near the reference (|e| <= 0.1,
// where that term outweighs the quadratic ones) it breaks wherever e points against k, about
// half of the directions: asserted at more than a quarter of the states (measured 35 %).
// Here alpha_3 is 3.8e4 times below the smallest -v' / |e|^2 met (the inertia spread
// mu_M / nu_M = 1.3e5 enters the proof's bound), so only the sign of the check says something.
TEST(Proposition5, InequalitiesHoldOnThePumaAndBreakWithoutGravityCancellation) {
  const model::Model m = load_shipped("puma560").model;
  const Gains gains{100.0, 100.0};
  const Measured r = check_inequalities(m, "pd_tracking", gains, 560);
  expect_all_hold(r);
  const Measured wrong = check_inequalities(m, "pd_setpoint", gains, 560, 0.1 * kDomain);
  EXPECT_GT(wrong.vdot_violations, wrong.states / 4)
      << "a law without gravity cancellation should break v' <= -alpha_3 |e|^2";
}

}  // namespace
}  // namespace arm::controller
