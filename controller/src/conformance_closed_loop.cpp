// The closed_loop conformance check (conformance.hpp): a 6 s run on the rigid plant towards a
// set point from a moving start, judged as the node judges every LYAPUNOV report.
//
// Tolerances and why:
//  - settled: |q'| < 1e-2 rad/s over the last second: well above the plant's rounding, well
//    below the 0.5 rad/s start.
//  - a certified law's error falls below 1 % of the initial error within 6 s (the laws' decay
//    rates with their defaults on the shipped robots are above 1/s).
//  - V never rises above a value it reached by more than 1e-6 V(0): the plant steps
//    semi-implicitly at dt = 1 ms (symplectic Euler), whose energy error on an oscillator of
//    natural frequency w is bounded by ~ w dt / 2 of the oscillating energy and does not
//    accumulate; with damping, V falls by 2 zeta w dt of the kinetic part each step, which
//    dominates that error except near the turning points where the error term vanishes too.
//    Measured rises are 0 for every certified built-in law; 1e-6 V(0) is the margin for rounding.
//  - the predicted V' integrates to the change of V within 1e-2 V(0): the sum is a rectangle
//    rule, its error O(dt) of the total change (measured below 1e-3 V(0)), a factor of ten.
//  - at least 500 intervals checked by the LyapunovMonitor before V reached its floor.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "arm/controller/certificate.hpp"
#include "arm/controller/lyapunov_monitor.hpp"
#include "arm/task/objective.hpp"
#include "conformance_support.hpp"

namespace arm::controller::conformance {
namespace {

// The task-encoding laws follow an objective: eq. 19 in joint space towards the same target,
// eps = 5 |q - target|^2 (a joint stiffness of 10 N m/rad); the other laws ignore it.
ReferenceAt towards(const model::Model& model, const Eigen::VectorXd& target) {
  auto goal = std::make_shared<task::Objective>();
  goal->id = 1;
  goal->goal_kind = task::GoalKind::kJoint;
  goal->q_goal = target;
  goal->tool = task::tool_point(model, "", Eigen::Vector3d::Zero());
  goal->terms.push_back({task::TermKind::kEndpointQuadratic, task::Space::kJoint, "goal", 5.0, {}});
  std::shared_ptr<const task::Objective> objective = goal;
  return [target, objective](double) {
    Reference r{
        target, Eigen::VectorXd::Zero(target.size()), Eigen::VectorXd::Zero(target.size()), {}, {}};
    r.objective = objective;
    return r;
  };
}

}  // namespace

CheckResult closed_loop(const Registry& registry, const std::string& name,
                        const ConformanceOptions& options, CertificateOutcome* outcome) {
  Recorder rec("closed_loop");
  const auto law = registry.create(name);
  const auto a = accepting_robot(*law, options, rec);
  if (!a) return rec.result();
  const int n = a->context.model.dof();
  plant::Plant plant(a->robot, rigid_plant_options());
  const Eigen::VectorXd q0 = Eigen::VectorXd::LinSpaced(n, 0.3, -0.4);
  plant.set_state(q0, Eigen::VectorXd::Constant(n, 0.5));
  const Eigen::VectorXd target = Eigen::VectorXd::LinSpaced(n, 0.8, 0.2);
  const Trace trace = run_closed_loop(plant, *law, towards(a->robot.model, target), 6.0);
  CertificateOutcome seen;
  seen.robot = a->robot.model.name;
  rec.note("robot " + seen.robot);

  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    const LyapunovReport& r = trace.lyapunov[k];
    if (!rec.expect(std::isfinite(r.value),
                    fmt::format("V is {} at t = {} s", r.value, trace.t[k])) ||
        !rec.expect(!r.equation.empty(), "a report without its equation") ||
        !rec.expect(
            r.certified || !r.reason.empty(),
            fmt::format("an uncertified report without a reason at t = {} s", trace.t[k]))) {
      return rec.result();
    }
  }
  const double speed = trace.max_speed_after(5.0);
  rec.expect(speed < 1e-2,
             fmt::format("not settled: |q'| up to {} rad/s after 5 s (bound 1e-2)", speed));
  const double e0 = (q0 - target).cwiseAbs().maxCoeff();
  const double final_error = trace.max_error_after(5.9);
  rec.note(fmt::format("final error {:.3g} rad (start {:.3g} rad)", final_error, e0));

  // The node's judgement on every report (the on-line check at default tolerances raises no
  // violation on a nominal run; a rest away from the target would). Certified from a time on,
  // or never: a certificate that comes and goes on this nominal run is a failure.
  LyapunovMonitor monitor;
  RestDetector rest;
  long checked = 0;
  std::size_t first = trace.t.size();
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    const auto& r = trace.lyapunov[k];
    CertificateInputs in;
    in.report = r;
    in.verdict = monitor.update({trace.t[k], r.value, r.derivative, r.certified, r.half_step_rate});
    checked += in.verdict.checked ? 1 : 0;
    in.set_point_law = law->objective_evaluation() == nullptr;
    in.rest = rest.update(trace.t[k], trace.qd[k], trace.error[k]);
    const CertificateJudgement j = judge_certificate(in);
    if (!rec.expect(j.status != CertificateStatus::kViolated,
                    fmt::format("CERT_VIOLATED at t = {} s: {}", trace.t[k], j.reason))) {
      return rec.result();
    }
    const bool certified = j.status == CertificateStatus::kCertified;
    if (certified && first == trace.t.size()) first = k;
    if (!certified && first < trace.t.size()) {
      rec.expect(false, fmt::format("certified from t = {} s, then not at t = {} s: {}",
                                    trace.t[first], trace.t[k], j.reason));
      return rec.result();
    }
    if (!certified &&
        std::find(seen.reasons.begin(), seen.reasons.end(), j.reason) == seen.reasons.end()) {
      seen.reasons.push_back(j.reason);
    }
  }
  if (first < trace.t.size()) seen.certified_from = trace.t[first];
  if (outcome != nullptr) *outcome = seen;
  if (!seen.certified_from) {
    rec.note("never certified: " + (seen.reasons.empty() ? std::string() : seen.reasons.back()));
    return rec.result();
  }
  rec.note(fmt::format("certified from t = {} s", *seen.certified_from));

  // The certified laws' strongest checks, from the first certified report on.
  rec.expect(checked > 500,
             fmt::format("only {} intervals checked before V reached its floor (> 500)", checked));
  rec.expect(final_error < 1e-2 * e0,
             fmt::format("certified, but the error is {} rad after 5.9 s (bound 1 % of {} rad)",
                         final_error, e0));
  const double v0 = trace.lyapunov[first].value;
  double lowest = v0, rise = 0.0, integral = 0.0;
  bool has_derivative = true;
  for (std::size_t k = first; k < trace.t.size(); ++k) {
    lowest = std::min(lowest, trace.lyapunov[k].value);
    rise = std::max(rise, trace.lyapunov[k].value - lowest);
    if (k + 1 < trace.t.size()) {
      has_derivative = has_derivative && trace.lyapunov[k].derivative.has_value();
      if (has_derivative) integral += *trace.lyapunov[k].derivative * (trace.t[k + 1] - trace.t[k]);
    }
  }
  rec.expect(rise <= 1e-6 * v0, fmt::format("V rose by {} (V(0) = {}; bound 1e-6 V(0))", rise, v0));
  rec.note(fmt::format("V(0) = {:.4g}, largest rise {:.3g}", v0, rise));
  if (has_derivative) {
    const double change = trace.lyapunov.back().value - v0;
    rec.expect(std::abs(integral - change) <= 1e-2 * v0,
               fmt::format("the integral of V' ({}) differs from the change of V ({}) by more "
                           "than 1e-2 V(0) = {}",
                           integral, change, 1e-2 * v0));
    rec.note(fmt::format("change of V {:.4g}, integral of V' {:.4g}", change, integral));
  }
  return rec.result();
}

}  // namespace arm::controller::conformance
