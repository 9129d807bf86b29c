#include "arm/controller/stall_detector.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>

namespace arm::controller {

std::optional<std::string> stall_options_problem(const StallOptions& o) {
  const std::pair<const char*, double> all[] = {
      {"velocity_threshold [rad/s]", o.velocity_threshold},
      {"gradient_threshold [N m]", o.gradient_threshold},
      {"task_gradient_threshold [N]", o.task_gradient_threshold},
      {"sigma_threshold [m/rad]", o.sigma_threshold},
      {"goal_tolerance [m or rad]", o.goal_tolerance},
      {"dwell_time [s]", o.dwell_time}};
  for (const auto& [name, v] : all) {
    if (!(v > 0.0) || !std::isfinite(v))
      return fmt::format("stall {} must be a finite number > 0, got {}", name, v);
  }
  return std::nullopt;
}

double smallest_singular_value(const Eigen::MatrixXd& j) {
  // The eigenvalues of the smaller Gram matrix are the squared singular values; fixed maximum
  // sizes keep both on the stack.
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
  Small gram;
  if (j.cols() < j.rows()) {
    gram = j.transpose() * j;
  } else {
    gram = j * j.transpose();
  }
  if (gram.size() == 0) return 0.0;
  Eigen::SelfAdjointEigenSolver<Small> eig(gram, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, eig.eigenvalues().minCoeff()));
}

void StallDetector::reset() {
  phase_ = Phase::kMoving;
  since_ = 0.0;
}

std::optional<StallEvent> StallDetector::update(double time, const Eigen::VectorXd& qd,
                                                const task::ObjectiveData& e) {
  const double speed = qd.norm();
  const double grad = e.gradient.norm();
  const bool has_task = e.task_gradient.allFinite();
  const double task_grad = has_task ? e.task_gradient.norm() : 0.0;
  const bool at_rest = speed < options_.velocity_threshold;
  // Without a goal there is nothing to stall short of; at the goal the law has done its job.
  const bool away = std::isfinite(e.goal_error) && e.goal_error > options_.goal_tolerance;
  if (!at_rest || !away) {
    // Moving again (with some hysteresis) re-arms the detector after a report.
    if (phase_ != Phase::kReported || speed > 2.0 * options_.velocity_threshold || !away)
      phase_ = Phase::kMoving;
    return std::nullopt;
  }
  if (phase_ == Phase::kReported) return std::nullopt;
  StallReason reason = StallReason::kNoProgress;
  double sigma = std::numeric_limits<double>::quiet_NaN();
  if (grad < options_.gradient_threshold) {
    sigma = smallest_singular_value(e.tool_jacobian);
    reason = has_task && task_grad >= options_.task_gradient_threshold &&
                     sigma < options_.sigma_threshold
                 ? StallReason::kSingularity
                 : StallReason::kLocalMinimum;
  }
  if (phase_ == Phase::kMoving || reason != candidate_) {
    phase_ = Phase::kCandidate;
    candidate_ = reason;
    since_ = time;
  }
  if (time - since_ < options_.dwell_time - 1e-9) return std::nullopt;
  phase_ = Phase::kReported;
  if (!std::isfinite(sigma)) sigma = smallest_singular_value(e.tool_jacobian);
  StallEvent ev;
  ev.reason = reason;
  ev.dwell = time - since_;
  ev.objective_value = e.value;
  ev.gradient_norm = grad;
  ev.task_gradient_norm = has_task ? task_grad : std::numeric_limits<double>::quiet_NaN();
  ev.velocity_norm = speed;
  ev.sigma_min = sigma;
  ev.goal_error = e.goal_error;
  switch (reason) {
    case StallReason::kSingularity:
      ev.text = fmt::format(
          "kinematic singularity: |D_q eps~| = {:.3g} N m < {} while |D_y eps| = {:.3g} N >= {} "
          "and sigma_min(Dg) = {:.3g} m/rad < {}: the task gradient lies in ker Dg^T",
          grad, options_.gradient_threshold, task_grad, options_.task_gradient_threshold, sigma,
          options_.sigma_threshold);
      break;
    case StallReason::kLocalMinimum:
      ev.text = fmt::format(
          "local minimum of the objective: |D_q eps~| = {:.3g} N m < {} with |q'| = {:.3g} rad/s "
          "< {} for {:.3g} s, {:.3g} from the goal (tolerance {}); sigma_min(Dg) = {:.3g} m/rad, "
          "|D_y eps| = {:.3g} N",
          grad, options_.gradient_threshold, speed, options_.velocity_threshold, ev.dwell,
          e.goal_error, options_.goal_tolerance, sigma, task_grad);
      break;
    case StallReason::kNoProgress:
      ev.text = fmt::format(
          "no progress: at rest (|q'| = {:.3g} rad/s < {}) for {:.3g} s with |D_q eps~| = {:.3g} "
          "N m >= {}: something other than the law holds the arm (a stop, saturation, friction)",
          speed, options_.velocity_threshold, ev.dwell, grad, options_.gradient_threshold);
      break;
  }
  return ev;
}

}  // namespace arm::controller
