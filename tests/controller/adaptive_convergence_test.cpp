// Adaptive computed torque, Koditschek (1987), sec. 5.3.1, in closed loop with the in-process
// rigid-body plant (rigid_plant_options: eq. 15, 1 kHz, zero-order hold): the unprojected law
// with M-hat^-1 of the estimate (adaptive_computed_torque) and the Craig-Hsu-Sastry law with the
// measured acceleration and parameter projection (craig_hsu_sastry).
//
// The arm: the planar 2-link; the controller's model has link 2 at 50 % of its mass, first
// moments and inertias (|p~| = 1.02 in the parameter units), so M-hat(q) is wrong but positive
// definite at the start. The reference moves both joints by two sines (0.3 rad at 1.1 rad/s,
// 0.1 rad at 2.9 rad/s; the second joint 13 % faster) about q = (0.3, 0.6), from rest on it.
// The reference model / error system gains are the laws' defaults (K1 = 100, K2 = 12).
//
// M-hat along a run is computed here from the recorded estimate through the regressor
// (M-hat e_j = Y(q, 0, e_j) p-hat - Y(q, 0, 0) p-hat), not by the laws' own function.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

#include "../model/test_support.hpp"
#include "adaptive_fixtures.hpp"
#include "arm/controller/lyapunov_monitor.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using testing::rigid_plant_options;
using testing::run_adaptive;

constexpr double kK1 = 100.0, kK2 = 12.0;  // [1/s^2], [1/s]: the laws' defaults

double max_abs_error(const testing::Trace& tr, double from, double to) {
  double m = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.t[k] >= from && tr.t[k] <= to) m = std::max(m, tr.error[k].cwiseAbs().maxCoeff());
  }
  return m;
}

struct LoopRun {
  testing::AdaptiveTrace trace;
  double smallest_m_hat_eigenvalue = std::numeric_limits<double>::infinity();  ///< [kg m^2]
  double largest_estimate_step = 0.0;  ///< max_k max_i |p-hat_k - p0|_i / scale_i (box units)
  double v_rise = 0.0, v0 = 0.0;       ///< of V = 1/2 E^T P_m E + 1/2 p~^T Gamma^-1 p~, here
};

LoopRun run_law(const char* law_name, double gamma, double duration) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  const model::Model guess = testing::with_body_scaled(robot.model, 1, 0.5);
  const auto law = default_registry().create(law_name);
  ControlContext c;
  c.model = guess;
  c.robot_model = robot.model;
  c.dt = rigid_plant_options().dt;
  const ConfigureResult r = law->configure(c, {{"gamma", {gamma}}});
  EXPECT_TRUE(r.ok) << r.reason;
  plant::Plant plant(robot, rigid_plant_options());
  const auto ref = testing::sines(Eigen::Vector2d(0.3, 0.6), {0.3, 0.1}, {1.1, 2.9});
  plant.set_state(ref(0.0).q, ref(0.0).qd);
  LoopRun out;
  out.trace = run_adaptive(plant, *law, ref, duration);
  // M-hat from the estimate in force at each sample, the box distance, and V written out.
  const Eigen::VectorXd p0 = model::parameters(guess);
  const Eigen::VectorXd p = model::parameters(robot.model);
  const Eigen::VectorXd scale = testing::documented_gamma(p0, 1.0).cwiseSqrt();
  const Eigen::VectorXd g = testing::documented_gamma(p0, gamma);
  model::Data d(guess);
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  double lowest_v = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < out.trace.loop.t.size(); ++k) {
    const Eigen::VectorXd& p_hat = k == 0 ? p0 : out.trace.estimate[k - 1].estimate;
    const Eigen::VectorXd& q = out.trace.loop.q[k];
    const Eigen::VectorXd g0 = model::regressor(guess, d, q, zero, zero) * p_hat;
    Eigen::Matrix2d m_hat;
    for (int j = 0; j < 2; ++j) {
      m_hat.col(j) = model::regressor(guess, d, q, zero, Eigen::Vector2d::Unit(j)) * p_hat - g0;
    }
    out.smallest_m_hat_eigenvalue =
        std::min(out.smallest_m_hat_eigenvalue,
                 Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(m_hat).eigenvalues()[0]);
    out.largest_estimate_step = std::max(out.largest_estimate_step,
                                         (p_hat - p0).cwiseAbs().cwiseQuotient(scale).maxCoeff());
    if (gamma > 0.0) {
      const Reference rk = ref(out.trace.loop.t[k]);
      const Eigen::VectorXd e = rk.q - q, ed = rk.qd - out.trace.loop.qd[k];
      const double v = 0.5 * (kK1 * e.squaredNorm() + kK2 * e.dot(ed) + ed.squaredNorm()) +
                       0.5 * (p - p_hat).cwiseAbs2().cwiseQuotient(g).sum();
      if (k == 0) out.v0 = v;
      lowest_v = std::min(lowest_v, v);
      out.v_rise = std::max(out.v_rise, v - lowest_v);
    }
  }
  return out;
}

// Convergence of the tracking error from a wrong but nonsingular estimate, with the laws'
// default rate gamma = 0.01, over 60 s. Tolerances: the error over the last 10 s is below a
// tenth of that over the first 10 s (measured 0.056 and 0.058 for the two laws) and below a tenth
// of the same law's without adaptation (gamma = 0, a computed torque with the wrong M-hat:
// measured late error 0.13 rad against 2.8e-3 and 3.0e-3 rad), so the convergence is the
// adaptation's; |p~| falls to below 40 % of its start (measured 0.25 and 0.27 of 1.02); M-hat
// stays positive definite (measured smallest eigenvalue 7.9e-3 and 7.4e-3 kg m^2 against the
// arm's 1.3e-2) and no guard or projection acts. For craig_hsu_sastry V (written out here with
// the documented Gamma, not the law's report) rises by at most 1e-4 V(0) (measured 3e-6): its
// V' = -E^T Q E holds in continuous time with the true q''; the law uses q' differenced over
// one period and filtered, and the plant holds the torque, both O(dt).
// Negative control, checked by hand once: with the sign of the adaptive law flipped in
// craig_hsu_sastry (p-hat -= ...) the late error is 1.7 rad, |p~| grows to 3.9, M-hat turns
// indefinite and V rises 92 V(0): every assertion but the first fails.
TEST(AdaptiveComputedTorque, TrackingErrorConvergesFromAWrongNonsingularEstimate) {
  for (const char* name : {"adaptive_computed_torque", "craig_hsu_sastry"}) {
    const LoopRun adaptive = run_law(name, 0.01, 60.0);
    const LoopRun fixed = run_law(name, 0.0, 60.0);
    const double early = max_abs_error(adaptive.trace.loop, 0.0, 10.0);
    const double late = max_abs_error(adaptive.trace.loop, 50.0, 60.0);
    const double late_fixed = max_abs_error(fixed.trace.loop, 50.0, 60.0);
    const double p0 = *adaptive.trace.estimate.front().error_norm;
    const double p_end = *adaptive.trace.estimate.back().error_norm;
    std::cout << name << ": early " << early << " late " << late << " rad (without adaptation "
              << late_fixed << "); |p~| " << p0 << " -> " << p_end << "; min eig M-hat "
              << adaptive.smallest_m_hat_eigenvalue << " kg m^2; interventions "
              << adaptive.trace.estimate.back().interventions << "; V rise / V0 "
              << adaptive.v_rise / adaptive.v0 << "\n";
    EXPECT_LT(late, 0.1 * early) << name;
    EXPECT_LT(late, 0.1 * late_fixed) << name;
    EXPECT_LT(p_end, 0.4 * p0) << name;
    EXPECT_GT(adaptive.smallest_m_hat_eigenvalue, 0.0) << name;
    EXPECT_EQ(adaptive.trace.estimate.back().interventions, 0) << name;
    if (std::string(name) == "craig_hsu_sastry") {
      EXPECT_LE(adaptive.v_rise, 1e-4 * adaptive.v0) << name;
    }
  }
}

// The loss of definiteness sec. 5.3.1 warns of: "while M is known to be positive definite ...
// the estimate at any given instant, M-hat, does not enjoy such a guarantee". At a rate 3000
// times the default (gamma = 30) the unprojected law's estimate leaves the set where M-hat > 0
// within 5 s, the guard has to act (measured: at 4967 of 5000 steps), and the estimate and the
// error run away (measured |p~| ~ 9e29, error ~ 6e8 rad: the guard keeps the command finite, not
// the loop stable). craig_hsu_sastry's projection ("arresting the adaptation when p-hat leaves a
// pre-determined compact region") keeps p-hat in its box p0 +- scale (to 1e-12) and the error
// bounded (measured 0.016 rad; asserted < 0.1 rad, a third of the reference's amplitude),
// although M-hat is indefinite there too (measured -0.42 kg m^2): the box alone does not keep
// M-hat > 0, which is why the law keeps the guard. Tolerances: the runaway is asserted as
// |p~| > 1e3 and an error > 1 rad, orders of magnitude from both the tracking regime and the
// projected law.
TEST(AdaptiveComputedTorque, AtAHighRateMHatLosesDefinitenessAndOnlyProjectionKeepsTheEstimate) {
  const LoopRun act = run_law("adaptive_computed_torque", 30.0, 5.0);
  const LoopRun chs = run_law("craig_hsu_sastry", 30.0, 5.0);
  for (const LoopRun* r : {&act, &chs}) {
    std::cout << (r == &act ? "adaptive_computed_torque" : "craig_hsu_sastry")
              << " gamma 30: min eig M-hat " << r->smallest_m_hat_eigenvalue << " kg m^2, |p~| "
              << *r->trace.estimate.back().error_norm << ", max error "
              << max_abs_error(r->trace.loop, 0.0, 5.0) << " rad, interventions "
              << r->trace.estimate.back().interventions << ", max |p-hat - p0| / scale "
              << r->largest_estimate_step << "\n";
  }
  EXPECT_LT(act.smallest_m_hat_eigenvalue, 0.0);
  EXPECT_GT(act.trace.estimate.back().interventions, 0);
  EXPECT_GT(*act.trace.estimate.back().error_norm, 1e3);
  EXPECT_GT(max_abs_error(act.trace.loop, 0.0, 5.0), 1.0);
  EXPECT_LE(chs.largest_estimate_step, 1.0 + 1e-12);
  EXPECT_LT(max_abs_error(chs.trace.loop, 0.0, 5.0), 0.1);
  EXPECT_LT(chs.smallest_m_hat_eigenvalue, 0.0);
}

}  // namespace
}  // namespace arm::controller
namespace arm::controller {
namespace {

// The hypothesis of the Craig-Hsu-Sastry proof that the box does not give: M-hat(q) > 0 along
// the whole motion. At gamma = 0.3 (30 times the default) the guard has to act 0.352 s in
// (measured), and V of the law's report then jumps to 12.4, 46 times its start (0.26), and falls
// again: a certificate that said CERTIFIED there (as the law did on 9977 of 10001 reports) would
// claim a bound that the motion broke. From the first guard action every report must be
// NO_CERTIFICATE, naming the lost definiteness; before it, and at the default rate throughout
// (where the guard never acts), the law keeps its certificate. Exact counts, no tolerance: the
// statuses are decisions, not measurements.
TEST(AdaptiveComputedTorque, CraigHsuSastryGivesUpItsCertificateOnceMHatLosesDefiniteness) {
  const LoopRun fast = run_law("craig_hsu_sastry", 0.3, 10.0);
  std::size_t first = fast.trace.loop.t.size();
  for (std::size_t k = 0; k < fast.trace.estimate.size(); ++k) {
    if (fast.trace.estimate[k].interventions > 0 &&
        fast.trace.loop.lyapunov[k].reason.find("guard acted at this state") != std::string::npos) {
      first = k;
      break;
    }
  }
  ASSERT_LT(first, fast.trace.loop.t.size()) << "the guard must act at gamma = 0.3";
  std::cout << "craig_hsu_sastry gamma 0.3: first guard action at t = " << fast.trace.loop.t[first]
            << " s\n";
  long certified_before = 0, certified_after = 0;
  for (std::size_t k = 0; k < fast.trace.loop.t.size(); ++k) {
    const LyapunovReport& r = fast.trace.loop.lyapunov[k];
    (k < first ? certified_before : certified_after) += r.certified ? 1 : 0;
    if (k > first && !r.certified &&
        r.reason.find("guard acted at this state") == std::string::npos) {
      EXPECT_NE(r.reason.find("lost positive definiteness"), std::string::npos) << r.reason;
    }
  }
  EXPECT_EQ(certified_before, static_cast<long>(first));
  EXPECT_EQ(certified_after, 0);
  const LoopRun slow = run_law("craig_hsu_sastry", 0.01, 10.0);
  for (const LyapunovReport& r : slow.trace.loop.lyapunov) ASSERT_TRUE(r.certified) << r.reason;
}

}  // namespace
}  // namespace arm::controller
