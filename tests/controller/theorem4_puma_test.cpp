// Theorem 4 (sec. 5.1.2, with Proposition 5 and eq. 26) on the PUMA 560: the high-gain PD
// tracking law of eq. 27 (pd_tracking) follows 20 reproducible random references whose speed is
// bounded by delta_0, and the error e = (q - q_r, q') stays inside the envelope
// |e(t)| <= exp(-decay t) chi + beta of theorem4_envelope() at every step. The test also
// measures how far inside, to show what the bound says and what it does not.
//
// The plant. The shipped PUMA 560 with its motors on, rigid transmissions, ideal current
// amplifiers in torque mode, and inductance, friction, saturation and hard stops off
// (puma_rotor_plant_options below). Its closed loop is eq. 15 with M(q) replaced by
// M(q) + J_r, J_r = diag(N^2 J_m) the rotors' reflected inertia (0.17 .. 2.3 kg m^2 here): J_r
// is constant, so Corollary 3 still holds and B(q, q') is the links' own, and Proposition 5
// applies with nu_M, mu_M of M + J_r. Why not the links alone (rigid_plant_options): the PUMA's
// link 6 has 3.9e-5 kg m^2 about its axis, so nu_M = 3.9e-5 and mu_M / nu_M ~ 1e5; Theorem 4's
// envelope then leaves every domain (the second test records it), and with one scalar kd the
// wrist's damping pole kd / nu_M would be far beyond what the plant's semi-implicit Euler keeps
// stable at 1 ms (kd dt / nu_M < 2, i.e. kd < 0.08 N m s/rad). The real PUMA's wrist is
// dominated by its rotors, which is what the chosen plant models.
//
// The envelope. The law's own envelope() samples nu_M, mu_M from the controller's model, which
// has no rotor inertia (model::Model carries none), so it cannot describe this plant. The test
// therefore calls theorem4_envelope() itself, the same function pd_tracking::envelope() calls,
// with the bounds of M + J_r sampled over the joint range (2000 reproducible random configurations;
// sampling estimates the extreme eigenvalues from inside, but the measured slack is at least 36, so
// a sampling error of a few per cent cannot matter) and eq. 25's mu_hat from
// sample_coriolis_bound() (the rotors add no Coriolis term).
//
// Gains. w = 10 rad/s (kp = w^2 = 100 N m/rad), kd = 100 N m s/rad (zeta = 5): natural
// frequencies sqrt(kp / M) of 4.2 .. 24 rad/s over the arm's inertias. For this kp, kd / kp = 1 s
// gives the smallest envelope. Higher gains do not help the bound: at the best kd for each kp
// (always kd / kp = 1 s) the decay rate is 0.0077 /s and the ultimate bound beta is 7.6e3 delta_0
// s at kp = 10, 7.6e4 at kp = 100, 7.6e5 at kp = 1000, growing like kp (alpha_2 / alpha_1 ~
// w^2 / nu_M, and eq. 26 makes gamma_0 > zeta^2 / nu_M).
//
// The domain and the references. The proof needs e in a ball of radius beta_B (eq. 26's beta,
// here kDomain = 1 in rad and rad/s stacked) on which the inertia bounds hold, i.e. q inside the
// sampled joint box; each reference therefore keeps every joint at least kDomain + its own
// excursion inside the box, and the test checks q stays in the box. A valid envelope needs
// chi + beta <= kDomain; with beta ~ 7.6e4 delta_0 s that allows delta_0 ~ 1e-5 rad/s at most:
// delta_0 = 5e-6 rad/s here. Each reference is q_r,i(t) = c_i + sum_k a_ik sin(W_ik t + phi_ik)
// (three terms per joint, W in [0.2, 2] rad/s), scaled so that
// sqrt(sum_i (sum_k |a_ik| W_ik)^2) = delta_0 >= |q_r'(t)| for every t. The arm starts at rest
// with a random initial error |q(0) - q_r(0)| in [5, 20] mrad.
//
// Run length. The envelope decays at 0.0077 /s (1 / rate = 130 s), while the arm's slowest
// closed-loop pole is about kp / kd = 1 /s. Runs of 20 s check the envelope over the part where
// the arm's error has settled to its tracking regime (20 time constants) and where the envelope
// is closest to it; one of the 20 references (the first) runs for 5 / decay_rate = 650 s, into
// the envelope's ultimate bound, to check the late part too.
//
// Tolerance: none (|e| <= envelope at every step, ratio >= 1 exactly). The plant's integration
// error is first order in dt (semi-implicit Euler, tests/plant), a relative 1e-3 of the error
// at most, against a measured slack of 36 at the closest.
//
// "Not vacuous": the ratio (chi + beta) / max_t |e(t)| of the envelope's peak to the measured
// peak error must be below 100 for every reference (measured: 36 .. 72). Any bound from a level
// set of Proposition 5's quadratic v loses sqrt(alpha_2 / alpha_1) (24 here) on the worst
// initial direction; 100 allows that and a factor 4. That is a statement about the transient.
// The test reports, and does not claim more than, the ultimate part: envelope(T) against the
// measured error over the second half of each run is loose by 1.0e5 .. 3.4e5, because the
// measured tracking error is of order delta_0 (|q'| follows |q_r'|) while beta is 7.6e4 delta_0 s
// (and after 20 s the envelope still carries 86 % of chi; the 650 s run is down to beta).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>

#include "../model/test_support.hpp"
#include "arm/controller/registry.hpp"
#include "arm/controller/tracking_envelope.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/plant/plant.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;

constexpr double kKp = 100.0;       // [N m/rad] w^2, w = 10 rad/s
constexpr double kKd = 100.0;       // [N m s/rad] 2 w zeta, zeta = 5
constexpr double kDomain = 1.0;     // [rad, rad/s stacked] eq. 26's beta
constexpr double kDelta0 = 5e-6;    // [rad/s] bound on |q_r'|
constexpr double kShortRun = 20.0;  // [s]
constexpr int kReferences = 20;

// Motors on with rigid transmissions: the rotors become the armature N^2 J_m of eq. 17.
plant::PlantOptions puma_rotor_plant_options() {
  plant::PlantOptions o;
  o.motors = true;
  o.inductance = false;
  o.flexible = false;
  o.friction = false;
  o.saturation = false;
  o.joint_limits = false;
  // Theorem 4 bounds the free arm's motion; the random references may fold the PUMA until its
  // links meet, and contact would add forces the theorem does not have.
  o.contact.enabled = false;
  return o;
}

// The box the bounds are sampled over (the joint range clamped to [-pi, pi], as
// model::sample_inertia_bounds and sample_coriolis_bound do) and the bounds of M + J_r there.
struct ArmBounds {
  Eigen::VectorXd lower, upper;  ///< [rad]
  double nu_M = 0.0, mu_M = 0.0, mu_hat = 0.0;
};

Eigen::VectorXd reflected_rotor_inertia(const model::RobotDescription& robot) {
  Eigen::VectorXd jr = Eigen::VectorXd::Zero(robot.model.dof());
  for (int i = 0; i < robot.model.dof(); ++i) {
    const model::ActuatorSpec& a = robot.actuators.at(static_cast<std::size_t>(i));
    if (a.motor) jr[i] = a.gear_ratio * a.gear_ratio * a.motor->rotor_inertia;
  }
  return jr;
}

ArmBounds bounds_with_rotors(const model::RobotDescription& robot, const Eigen::VectorXd& jr,
                             int samples) {
  const model::Model& m = robot.model;
  const int n = m.dof();
  ArmBounds b;
  b.lower.resize(n);
  b.upper.resize(n);
  for (int i = 0; i < n; ++i) {
    const model::Joint& j = m.bodies[static_cast<std::size_t>(i)].joint;
    b.lower[i] = std::max(j.lower, -std::numbers::pi);
    b.upper[i] = std::min(j.upper, std::numbers::pi);
  }
  model::Data d(m);
  std::mt19937_64 rng(11);
  b.nu_M = std::numeric_limits<double>::infinity();
  Eigen::VectorXd q(n);
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < n; ++i)
      q[i] = std::uniform_real_distribution<double>(b.lower[i], b.upper[i])(rng);
    const Eigen::MatrixXd total = model::mass_matrix(m, d, q) + Eigen::MatrixXd(jr.asDiagonal());
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(total).eigenvalues();
    b.nu_M = std::min(b.nu_M, ev[0]);
    b.mu_M = std::max(b.mu_M, ev[n - 1]);
  }
  b.mu_hat = sample_coriolis_bound(m, samples, 12);
  return b;
}

// q_r(t) = c + sum_k a_k sin(W_k t + phi_k) per joint, |q_r'(t)| <= speed_bound for all t.
struct SineReference {
  Eigen::VectorXd centre;
  Eigen::MatrixXd amplitude, rate, phase;  // n x kTerms
  double speed_bound = 0.0;                // [rad/s] sqrt(sum_i (sum_k |a_ik| W_ik)^2)
  [[nodiscard]] Eigen::VectorXd q(double t) const {
    return centre +
           (amplitude.array() * (rate.array() * t + phase.array()).sin()).matrix().rowwise().sum();
  }
  [[nodiscard]] Eigen::VectorXd qd(double t) const {
    return (amplitude.array() * rate.array() * (rate.array() * t + phase.array()).cos())
        .matrix()
        .rowwise()
        .sum();
  }
};

SineReference random_reference(const ArmBounds& box, double delta0, std::mt19937& rng) {
  constexpr int kTerms = 3;
  const auto n = box.lower.size();
  SineReference r;
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> rate(0.2, 2.0), phase(0.0, 2.0 * std::numbers::pi);
  r.amplitude.resize(n, kTerms);
  r.rate.resize(n, kTerms);
  r.phase.resize(n, kTerms);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int k = 0; k < kTerms; ++k) {
      r.amplitude(i, k) = normal(rng);
      r.rate(i, k) = rate(rng);
      r.phase(i, k) = phase(rng);
    }
  }
  const double bound =
      (r.amplitude.cwiseAbs().array() * r.rate.array()).matrix().rowwise().sum().norm();
  r.amplitude *= delta0 / bound;
  r.speed_bound = (r.amplitude.cwiseAbs().array() * r.rate.array()).matrix().rowwise().sum().norm();
  // Centre: every joint stays kDomain + its excursion inside the box, so |q - q_r| <= kDomain
  // keeps q where the bounds were sampled.
  r.centre.resize(n);
  const Eigen::VectorXd excursion = r.amplitude.cwiseAbs().rowwise().sum();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double margin = kDomain + excursion[i];
    r.centre[i] =
        std::uniform_real_distribution<double>(box.lower[i] + margin, box.upper[i] - margin)(rng);
  }
  return r;
}

struct Measured {
  double closest = std::numeric_limits<double>::infinity();  ///< min_t envelope(t) / |e(t)|
  double peak_error = 0.0;                                   ///< max_t |e(t)| [rad, rad/s stacked]
  double late_error = 0.0;            ///< max |e| over the second half of the run
  double envelope_end = 0.0;          ///< envelope(T)
  double peak_reference_speed = 0.0;  ///< max_t |q_r'(t)| [rad/s]
  long steps = 0, outside_box = 0;
};

// eq. 27 on the plant from rest at q_r(0) + e1_0; |e| against the envelope at every step.
Measured track(const model::RobotDescription& robot, ControlLaw& law, const SineReference& ref,
               const ArmBounds& box, const Eigen::VectorXd& e1_0, const Envelope& env,
               double duration) {
  const int n = robot.model.dof();
  plant::Plant plant(robot, puma_rotor_plant_options());
  plant.set_state(ref.q(0.0) + e1_0, Eigen::VectorXd::Zero(n));
  Measured out;
  const double t0 = plant.time();
  const auto steps = static_cast<long>(std::llround(duration / plant.dt()));
  Reference r;
  r.qd = Eigen::VectorXd::Zero(n);  // "unknown" to the law (eq. 27 never reads it)
  r.qdd = Eigen::VectorXd::Zero(n);
  for (long k = 0; k <= steps; ++k) {
    const plant::Measurement& y = plant.measurement();
    const double t = plant.time() - t0;
    r.q = ref.q(t);
    const JointState state{t, y.q, y.qd};
    if (k == 0) law.activate(state, r);
    const double e = std::sqrt((y.q - r.q).squaredNorm() + y.qd.squaredNorm());
    out.closest = std::min(out.closest, env.at(t) / e);
    out.peak_error = std::max(out.peak_error, e);
    if (t >= duration / 2) out.late_error = std::max(out.late_error, e);
    out.peak_reference_speed = std::max(out.peak_reference_speed, ref.qd(t).norm());
    if ((y.q.array() < box.lower.array()).any() || (y.q.array() > box.upper.array()).any())
      ++out.outside_box;
    ++out.steps;
    if (k < steps) plant.step({plant::InputMode::kTorque, law.compute(state, r)});
  }
  out.envelope_end = env.at(duration);
  return out;
}

std::unique_ptr<ControlLaw> pd_tracking(const model::RobotDescription& robot) {
  auto law = default_registry().create("pd_tracking");
  ControlContext c;
  c.model = robot.model;
  c.robot_model = robot.model;
  c.dt = puma_rotor_plant_options().dt;
  const ConfigureResult r = law->configure(c, {{"kp", {kKp}}, {"kd", {kKd}}});
  EXPECT_TRUE(r.ok) << r.reason;
  return law;
}

TEST(Theorem4Puma, TrackingErrorStaysInsideTheEnvelopeFor20RandomBoundedSpeedReferences) {
  const auto started = std::chrono::steady_clock::now();
  const model::RobotDescription robot = load_shipped("puma560");
  const ArmBounds box = bounds_with_rotors(robot, reflected_rotor_inertia(robot), 2000);
  const double w = std::sqrt(kKp), zeta = kKd / (2.0 * w);
  const TrackingProblem problem{w, zeta, box.nu_M, box.mu_M, box.mu_hat, kDomain, kDelta0};
  std::cout << "PUMA 560 + rotors: nu_M " << box.nu_M << ", mu_M " << box.mu_M << ", mu_hat "
            << box.mu_hat << " kg m^2; w " << w << " rad/s, zeta " << zeta << ", delta_0 "
            << kDelta0 << " rad/s, domain " << kDomain << "\n";
  auto law = pd_tracking(robot);
  std::mt19937 rng(560);
  double worst_closest = std::numeric_limits<double>::infinity(), worst_peak_ratio = 0.0;
  double best_peak_ratio = std::numeric_limits<double>::infinity();
  double tightest_late = std::numeric_limits<double>::infinity(), loosest_late = 0.0;
  for (int run = 0; run < kReferences; ++run) {
    const SineReference ref = random_reference(box, kDelta0, rng);
    ASSERT_LE(ref.speed_bound, kDelta0 * (1.0 + 1e-12));
    const Eigen::VectorXd direction =
        model::testing::random_vector(robot.model.dof(), 1.0, rng).normalized();
    const double e0 = std::uniform_real_distribution<double>(0.005, 0.02)(rng);
    const TrackingEnvelope t4 = theorem4_envelope(problem, e0);
    ASSERT_TRUE(t4.valid) << "run " << run << ": " << t4.reason;
    if (run == 0) {
      std::cout << "  gamma0 " << t4.gamma0 << " (eq. 26: > " << t4.gamma0_min << "), decay "
                << t4.envelope.decay_rate << " /s, chi / |e0| " << t4.envelope.chi / e0 << ", beta "
                << t4.envelope.ultimate << " = " << t4.envelope.ultimate / kDelta0
                << " delta_0 s\n";
    }
    const double duration = run == 0 ? 5.0 / t4.envelope.decay_rate : kShortRun;
    const Measured m = track(robot, *law, ref, box, e0 * direction, t4.envelope, duration);
    const double peak_ratio = (t4.envelope.chi + t4.envelope.ultimate) / m.peak_error;
    const double late_ratio = m.envelope_end / m.late_error;
    std::cout << "  run " << run << " (" << duration << " s): |e0| " << e0 << ", peak |e| "
              << m.peak_error << ", envelope peak / measured peak " << peak_ratio
              << ", closest envelope / |e| " << m.closest << ", late |e| " << m.late_error
              << ", envelope(T) / late |e| " << late_ratio << ", max |q_r'| / delta_0 "
              << m.peak_reference_speed / kDelta0 << "\n";
    EXPECT_GE(m.closest, 1.0) << "run " << run << ": the error left the Theorem 4 envelope";
    EXPECT_LT(peak_ratio, 100.0) << "run " << run << ": the envelope says too little";
    EXPECT_EQ(m.outside_box, 0) << "run " << run << ": q left the box the bounds hold on";
    EXPECT_LE(m.peak_reference_speed, kDelta0);
    worst_closest = std::min(worst_closest, m.closest);
    worst_peak_ratio = std::max(worst_peak_ratio, peak_ratio);
    best_peak_ratio = std::min(best_peak_ratio, peak_ratio);
    tightest_late = std::min(tightest_late, late_ratio);
    loosest_late = std::max(loosest_late, late_ratio);
  }
  std::cout << "20 references: closest envelope / |e| " << worst_closest
            << "; envelope peak / measured peak in [" << best_peak_ratio << ", " << worst_peak_ratio
            << "]; envelope(T) / late |e| in [" << tightest_late << ", " << loosest_late << "]; "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()
            << " s\n";
}

// What the law itself reports for the same request: its envelope() samples the controller's
// model, the links without rotors, where nu_M is link 6's 3.9e-5 kg m^2. Theorem 4 then has no
// certificate on this domain (the envelope's peak leaves it by orders of magnitude), which is why
// the test above uses the plant's M + J_r. If the law learns the actuators' inertia, this test
// fails and the test above can use envelope() directly.
TEST(Theorem4Puma, TheLinksOnlyModelGivesNoCertificateForTheSameReferences) {
  const model::RobotDescription robot = load_shipped("puma560");
  auto law = pd_tracking(robot);
  EnvelopeRequest request;
  request.e0_norm = 0.01;
  request.reference_speed_bound = kDelta0;
  request.domain_radius = kDomain;
  const std::optional<CertificateEnvelope> env = law->envelope(request);
  ASSERT_TRUE(env.has_value());
  std::cout << "pd_tracking::envelope on the links-only model: "
            << (env->valid ? "valid" : env->reason) << "\n";
  EXPECT_FALSE(env->valid);
  EXPECT_NE(env->reason.find("leaves the domain"), std::string::npos) << env->reason;
}

}  // namespace
}  // namespace arm::controller
