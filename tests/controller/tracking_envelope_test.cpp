// Theorem 2 and Theorem 4 (with Proposition 5 and eq. 26) as computed by tracking_envelope.hpp,
// checked against a closed form and against closed loops on the plant library.
#include "arm/controller/tracking_envelope.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "../model/test_support.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"
#include "closed_loop.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using testing::rigid_plant_options;
using testing::run_closed_loop;

// x' = -a x + d, |d| <= D, v = x^2 / 2: alpha_1 = alpha_2 = 1/2, alpha_3 = a, alpha_4 = D, so
// Theorem 2 gives |x(t)| <= exp(-a t) |x0| + D / a. With d = D constant the exact solution is
// exp(-a t) x0 + (D / a)(1 - exp(-a t)): below the envelope at every t and reaching its limit
// D / a (the envelope is tight there). Tolerance 1e-12: closed forms in double precision.
TEST(TrackingEnvelope, Theorem2IsTightOnTheScalarClosedForm) {
  const double a = 2.0, d = 0.3, x0 = 1.5;
  const Envelope env = theorem2_envelope({0.5, 0.5, a, d}, x0);
  EXPECT_NEAR(env.decay_rate, a, 1e-12);
  EXPECT_NEAR(env.chi, x0, 1e-12);
  EXPECT_NEAR(env.ultimate, d / a, 1e-12);
  for (double t = 0.0; t < 20.0; t += 0.01) {
    const double x = std::exp(-a * t) * x0 + d / a * (1.0 - std::exp(-a * t));
    ASSERT_LE(x, env.at(t) + 1e-12) << "t = " << t;
  }
  const double x_late = std::exp(-a * 20.0) * x0 + d / a * (1.0 - std::exp(-a * 20.0));
  EXPECT_NEAR(env.at(20.0), x_late, 1e-12);
}

// eq. 25 on the planar 2-link: B(q, u) u = h sin(q2) [-(2 u1 u2 + u2^2), u1^2] with
// h = m2 l1 lc2 (the classical form). Its largest norm over unit u and q2 = +-pi/2 is a number
// we can find by a dense scan; the sampled estimate must approach it from below (within 5 %:
// 2000 random configurations x 16 random directions cover the two-dimensional maximisation).
TEST(TrackingEnvelope, SampledCoriolisBoundApproachesTheTwoLinkClosedFormFromBelow) {
  const model::Model m = load_shipped("planar_2link").model;
  model::Data d(m);
  // h from the model itself: B(q, u) u at q2 = pi/2, u = (1, 0) is h (0, 1).
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2), u = Eigen::VectorXd::Zero(2);
  q[1] = M_PI / 2;
  u[0] = 1.0;
  const double h = std::abs(model::coriolis(m, d, q, u)[1]);
  double dense = 0.0;
  for (double th = 0.0; th < 2 * M_PI; th += 1e-4) {
    const double u1 = std::cos(th), u2 = std::sin(th);
    dense = std::max(dense, h * std::hypot(2 * u1 * u2 + u2 * u2, u1 * u1));
  }
  const double sampled = sample_coriolis_bound(m, 2000, 7);
  std::cout << "2-link mu_hat: dense scan " << dense << ", sampled " << sampled << " kg m^2\n";
  EXPECT_LE(sampled, dense * (1 + 1e-9));
  EXPECT_GE(sampled, 0.95 * dense);
  EXPECT_EQ(sample_coriolis_bound(load_shipped("pendulum_1dof").model, 50, 1), 0.0);
}

struct Tracked {
  double worst_ratio = 0.0;   ///< max over t of |e(t)| / envelope(t)
  double late_error = 0.0;    ///< max |e| over the last half
  double late_bound = 0.0;    ///< the envelope at the end
  double slack_at_end = 0.0;  ///< envelope(T) / max |e| over the last half
};

// eq. 27 on the rigid plant, reference q_r(t) = q0 + A sin(W t) (|q_r'| <= A W sqrt(n)), from
// rest at q = q0 + e0_offset; e = (q - q_r, q') stacked, compared with the envelope each step.
Tracked track(const model::RobotDescription& robot, double omega, double zeta, double amplitude,
              double rate, const Eigen::VectorXd& q0, double e0_offset, const Envelope& env,
              double duration) {
  const int n = robot.model.dof();
  auto law = default_registry().create("pd_tracking");
  ControlContext c;
  c.model = robot.model;
  c.robot_model = robot.model;
  const ConfigureResult r =
      law->configure(c, {{"kp", {omega * omega}}, {"kd", {2.0 * omega * zeta}}});
  EXPECT_TRUE(r.ok) << r.reason;
  plant::Plant plant(robot, rigid_plant_options());
  plant.set_state(q0 + Eigen::VectorXd::Constant(n, e0_offset), Eigen::VectorXd::Zero(n));
  auto reference = [=](double t) {
    Reference ref;
    ref.q = q0 + Eigen::VectorXd::Constant(n, amplitude * std::sin(rate * t));
    ref.qd = Eigen::VectorXd::Zero(n);  // "unknown" to the law (eq. 27 never reads it)
    ref.qdd = Eigen::VectorXd::Zero(n);
    return ref;
  };
  const auto trace = run_closed_loop(plant, *law, reference, duration);
  Tracked out;
  for (std::size_t i = 0; i < trace.t.size(); ++i) {
    Eigen::VectorXd e(2 * n);
    e << trace.error[i], trace.qd[i];
    out.worst_ratio = std::max(out.worst_ratio, e.norm() / env.at(trace.t[i]));
    if (trace.t[i] >= duration / 2) out.late_error = std::max(out.late_error, e.norm());
  }
  out.late_bound = env.at(duration);
  out.slack_at_end = out.late_bound / out.late_error;
  return out;
}

// Theorem 4 on the 1-DOF arm (M constant, so nu_M = mu_M = M and mu_hat = 0; gravity along the
// joint axis): the error stays inside the envelope at every step. Gains: natural frequency
// sqrt(kp / M) = 5 rad/s and damping ratio 0.7 (zeta = 0.7 sqrt(M) in eq. 27's units). The
// reference swings 0.5 rad at 1 rad/s (delta_0 = 0.5 rad/s) from an initial error of 0.3 rad.
// Tolerance: none beyond the plant's own accuracy (a ratio <= 1 everywhere): the plant integrates
// eq. 15 with an error of order (w_n dt)^2 ~ 2.5e-5 relative, far inside the envelope's slack.
// The envelope must also say something: its limit is within 30x of the measured late error (the
// Lyapunov bound is conservative by the eigenvalue spread of P), and an envelope computed for
// a reference 30 times slower than the real one is violated, which shows the check can fail.
TEST(TrackingEnvelope, PendulumTrackingStaysInsideTheTheorem4Envelope) {
  const model::RobotDescription robot = load_shipped("pendulum_1dof");
  model::Data d(robot.model);
  const double m = model::mass_matrix(robot.model, d, Eigen::VectorXd::Zero(1))(0, 0);
  const double omega = std::sqrt(m), zeta = 0.7 * std::sqrt(m);
  const double amplitude = 0.5, rate = 0.2, e0 = 0.3;
  TrackingProblem p{omega, zeta, m, m, 0.0, 50.0, amplitude * rate};
  const TrackingEnvelope t4 = theorem4_envelope(p, e0);
  ASSERT_TRUE(t4.valid) << t4.reason;
  std::cout << "pendulum: gamma0 " << t4.gamma0 << " (eq. 26 bound " << t4.gamma0_min << "), decay "
            << t4.envelope.decay_rate << " /s, chi " << t4.envelope.chi << ", ultimate "
            << t4.envelope.ultimate << "\n";
  const Tracked run =
      track(robot, omega, zeta, amplitude, rate, Eigen::VectorXd::Zero(1), e0, t4.envelope, 20.0);
  std::cout << "  worst |e| / envelope " << run.worst_ratio << ", late |e| " << run.late_error
            << ", envelope at the end " << run.late_bound << " (slack x" << run.slack_at_end
            << ")\n";
  EXPECT_LE(run.worst_ratio, 1.0);
  EXPECT_LT(run.slack_at_end, 30.0) << "the envelope is too loose to say anything";

  TrackingProblem understated = p;
  understated.delta0 = p.delta0 / 30.0;
  const TrackingEnvelope wrong = theorem4_envelope(understated, e0);
  ASSERT_TRUE(wrong.valid) << wrong.reason;
  const Tracked bad = track(robot, omega, zeta, amplitude, rate, Eigen::VectorXd::Zero(1), e0,
                            wrong.envelope, 20.0);
  EXPECT_GT(bad.worst_ratio, 1.0) << "an envelope for a slower reference must be violated";
}

// The same on the planar 2-link (gravity in the plane, cancelled by the law), where M varies and
// the Coriolis term needs the domain condition of eq. 26. nu_M, mu_M and mu_hat are sampled
// over the joint range (reproducible random draws); delta_0 = A W sqrt(2) (both joints move
// together). What the theorem gives here is weak, and the test records it: the inertia spread mu_M
// / nu_M = 25 makes the envelope's rate alpha_3 / (2 alpha_2) about 0.002 /s and its limit about
// 2700 delta_0, so it only stays inside a 1 rad domain for a reference slower than 4e-4 rad/s (A =
// 1 mrad here); with delta_0 = 0.006 rad/s it leaves the domain and no certificate is given
// (checked below). The first check can still fail: a wrong sign or a missing gravity term would
// carry the error past the envelope within the 20 s.
TEST(TrackingEnvelope, TwoLinkTrackingStaysInsideTheTheorem4Envelope) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  const model::InertiaBounds ib = model::sample_inertia_bounds(robot.model, 2000, 3);
  const double mu_hat = sample_coriolis_bound(robot.model, 2000, 5);
  const double m_mid = std::sqrt(ib.smallest * ib.largest);
  const double omega = std::sqrt(m_mid), zeta = 0.7 * std::sqrt(m_mid);
  const double amplitude = 1e-3, rate = 0.2, e0 = 0.02;
  TrackingProblem p{
      omega, zeta, ib.smallest, ib.largest, mu_hat, 1.0, amplitude * rate * std::sqrt(2.0)};
  const TrackingEnvelope t4 = theorem4_envelope(p, e0 * std::sqrt(2.0));
  std::cout << "2-link: nu_M " << ib.smallest << ", mu_M " << ib.largest << ", mu_hat " << mu_hat
            << "; " << (t4.valid ? "valid" : t4.reason) << "; gamma0 " << t4.gamma0 << ", decay "
            << t4.envelope.decay_rate << " /s, chi " << t4.envelope.chi << ", ultimate "
            << t4.envelope.ultimate << "\n";
  ASSERT_TRUE(t4.valid) << t4.reason;
  Eigen::VectorXd q0(2);
  q0 << 0.3, 0.6;
  const Tracked run = track(robot, omega, zeta, amplitude, rate, q0, e0, t4.envelope, 20.0);
  std::cout << "  worst |e| / envelope " << run.worst_ratio << ", late |e| " << run.late_error
            << ", envelope at the end " << run.late_bound << " (slack x" << run.slack_at_end
            << ")\n";
  EXPECT_LE(run.worst_ratio, 1.0);

  TrackingProblem faster = p;
  faster.delta0 = 0.02 * rate * std::sqrt(2.0);
  const TrackingEnvelope none = theorem4_envelope(faster, e0 * std::sqrt(2.0));
  EXPECT_FALSE(none.valid);
  EXPECT_NE(none.reason.find("leaves the domain"), std::string::npos) << none.reason;
}

TEST(TrackingEnvelope, RefusesWhatTheTheoremDoesNotCover) {
  TrackingProblem p{1.0, 0.5, 0.1, 0.2, 0.0, 1.0, 0.001};
  EXPECT_TRUE(theorem4_envelope(p, 0.05).valid);
  EXPECT_NE(theorem4_envelope(p, 2.0).reason.find("outside the domain"), std::string::npos);
  TrackingProblem fast = p;
  fast.delta0 = 100.0;  // the ultimate bound exceeds the domain
  EXPECT_NE(theorem4_envelope(fast, 0.05).reason.find("leaves the domain"), std::string::npos);
  TrackingProblem bad = p;
  bad.zeta = 0.0;
  EXPECT_FALSE(theorem4_envelope(bad, 0.05).valid);
  bad = p;
  bad.mu_M = 0.05;  // below nu_M
  EXPECT_NE(theorem4_envelope(bad, 0.05).reason.find("nu_M <= mu_M"), std::string::npos);
}

// The constants the on-line envelope uses (sampled_arm_bounds: 500 configurations, 50 % margin)
// enclose the extremes found by 20,000 configurations of other seeds on every shipped robot:
// nu_M below, mu_M and mu_hat above. Without the margin the 500-sample values lie inside the
// denser estimates (the printed gaps: up to 17 % for mu_hat on the PUMA), so a bound taken from
// inside would be too tight.
TEST(TrackingEnvelope, MarginedSampledBoundsEncloseADenserSampleOnEveryShippedRobot) {
  for (const char* name : {"pendulum_1dof", "planar_2link", "puma560", "panda"}) {
    SCOPED_TRACE(name);
    const model::Model m = load_shipped(name).model;
    const ArmBounds b = sampled_arm_bounds(m);
    EXPECT_EQ(b.margin, kSampledBoundMargin);
    const model::InertiaBounds dense = model::sample_inertia_bounds(m, 20000, 11);
    const double mu_hat = sample_coriolis_bound(m, 20000, 13);
    const ArmBounds raw = sampled_arm_bounds(m, kSampledBoundSamples, 0.0);
    std::cout << name << ": 500 samples within " << 100.0 * (raw.nu_M / dense.smallest - 1.0)
              << " % (nu_M), " << 100.0 * (1.0 - raw.mu_M / dense.largest) << " % (mu_M), "
              << 100.0 * (mu_hat > 0.0 ? 1.0 - raw.mu_hat / mu_hat : 0.0)
              << " % (mu_hat) of 20,000\n";
    EXPECT_LE(b.nu_M, dense.smallest);
    EXPECT_GE(b.mu_M, dense.largest);
    EXPECT_GE(b.mu_hat, mu_hat);
    EXPECT_NE(b.describe().find("50 % safety margin"), std::string::npos) << b.describe();
  }
}

}  // namespace
}  // namespace arm::controller
