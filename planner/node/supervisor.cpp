#include "supervisor.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "arm/planner/planner_registry.hpp"

namespace arm::planner {

const char* to_string(SupervisorMode mode) {
  switch (mode) {
    case SupervisorMode::kIdle:
      return "idle";
    case SupervisorMode::kGradient:
      return "gradient";
    case SupervisorMode::kTracking:
      return "tracking";
  }
  return "unknown";
}

const char* to_string(SupervisorEvent event) {
  switch (event) {
    case SupervisorEvent::kTask:
      return "task";
    case SupervisorEvent::kStallPlanned:
      return "stall_planned";
    case SupervisorEvent::kPlanFailed:
      return "plan_failed";
    case SupervisorEvent::kNearGoal:
      return "near_goal";
    case SupervisorEvent::kStallIgnored:
      return "stall_ignored";
  }
  return "unknown";
}

Supervisor::Supervisor(const model::Model& model, SupervisorOptions options)
    : model_(model), options_(std::move(options)) {
  if (find_planner(options_.planner) == nullptr) {
    throw std::invalid_argument(fmt::format("supervisor planner '{}' is unknown; planners: {}",
                                            options_.planner, known_planner_list()));
  }
  if (!(options_.time_limit > 0.0) || !std::isfinite(options_.time_limit)) {
    throw std::invalid_argument(
        fmt::format("supervisor time_limit must be > 0 s, got {}", options_.time_limit));
  }
  if (!(options_.handback_distance > 0.0) || !std::isfinite(options_.handback_distance)) {
    throw std::invalid_argument(fmt::format(
        "supervisor handback_distance must be > 0 (m or rad), got {}", options_.handback_distance));
  }
  if (!(options_.settle_time >= 0.0) || !std::isfinite(options_.settle_time)) {
    throw std::invalid_argument(
        fmt::format("supervisor settle_time must be >= 0 s, got {}", options_.settle_time));
  }
  if (!(options_.tracking_hold >= 0.0) || !std::isfinite(options_.tracking_hold)) {
    throw std::invalid_argument(
        fmt::format("supervisor tracking_hold must be >= 0 s, got {}", options_.tracking_hold));
  }
  if (!(options_.reselect_period > 0.0) || !std::isfinite(options_.reselect_period)) {
    throw std::invalid_argument(
        fmt::format("supervisor reselect_period must be > 0 s, got {}", options_.reselect_period));
  }
  if (options_.reselects < 0) {
    throw std::invalid_argument(
        fmt::format("supervisor reselects must be >= 0, got {}", options_.reselects));
  }
  if (options_.max_attempts < 1) {
    throw std::invalid_argument(
        fmt::format("supervisor max_attempts must be >= 1, got {}", options_.max_attempts));
  }
}

double Supervisor::goal_error(const Eigen::VectorXd& q) {
  if (!objective_ || !data_ || q.size() != model_.dof() || !q.allFinite())
    return std::numeric_limits<double>::quiet_NaN();
  evaluate(model_, *objective_, *data_, q);
  return data_->goal_error;
}

SupervisorDecision Supervisor::on_task(const task::Objective& objective, const Eigen::VectorXd& q) {
  SupervisorDecision d;
  d.event = SupervisorEvent::kTask;
  d.from = mode_;
  planning_ = false;
  attempts_ = 0;
  if (objective.goal_kind == task::GoalKind::kNone) {
    objective_.reset();
    data_.reset();
    mode_ = SupervisorMode::kIdle;
    d.to = mode_;
    d.goal_error = std::numeric_limits<double>::quiet_NaN();
    d.reason = fmt::format("objective {} v{} has no goal to plan to: not supervised", objective.id,
                           objective.version);
    return d;
  }
  objective_ = objective;
  data_.emplace(model_, *objective_);
  const task::FramePoint tool = task::frame_point(model_, objective_->tool);
  tool_frame_ = tool.frame;
  tool_offset_ = tool.offset;
  mode_ = SupervisorMode::kGradient;
  d.to = mode_;
  d.goal_error = goal_error(q);
  d.reason = fmt::format("objective {} v{}: the gradient law descends it (goal error {:.4g})",
                         objective.id, objective.version, d.goal_error);
  return d;
}

std::variant<PlanRequest, SupervisorDecision> Supervisor::on_stall(const StallReport& stall) {
  SupervisorDecision ignored;
  ignored.event = SupervisorEvent::kStallIgnored;
  ignored.from = ignored.to = mode_;
  ignored.goal_error = goal_error(stall.q);
  if (mode_ != SupervisorMode::kGradient || planning_) {
    ignored.reason = fmt::format("a stall while in {} mode{}: ignored", to_string(mode_),
                                 planning_ ? " (planning)" : "");
    return ignored;
  }
  if (stall.objective_id != objective_->id || stall.objective_version != objective_->version) {
    ignored.reason =
        fmt::format("a stall of objective {} v{}, not of the supervised {} v{}", stall.objective_id,
                    stall.objective_version, objective_->id, objective_->version);
    return ignored;
  }
  if (stall.q.size() != model_.dof() || !stall.q.allFinite()) {
    ignored.reason = fmt::format("a stall with {} joint positions (or non-finite ones); {} needed",
                                 stall.q.size(), model_.dof());
    return ignored;
  }
  if (attempts_ >= options_.max_attempts) {
    ignored.reason = fmt::format("a stall after {} plans for objective {} v{} (max_attempts)",
                                 attempts_, objective_->id, objective_->version);
    return ignored;
  }
  ++attempts_;
  planning_ = true;
  PlanRequest r;
  r.planner = options_.planner;
  r.q_start = stall.q;
  r.goal_kind = objective_->goal_kind;
  r.q_goal = objective_->q_goal;
  r.goal_position = objective_->goal_position;
  r.goal_orientation = objective_->goal_orientation;
  r.tool_link = tool_frame_;
  r.tool_point = tool_offset_;
  r.obstacles = objective_->obstacles;
  r.params = options_.params;
  r.time_limit = options_.time_limit;
  r.seed = static_cast<std::uint32_t>(attempts_);  // the same stall plans the same path
  return r;
}

SupervisorDecision Supervisor::on_plan(const PlanOutcome& outcome, const Eigen::VectorXd& q) {
  SupervisorDecision d;
  d.from = mode_;
  d.goal_error = goal_error(q);
  planning_ = false;
  if (mode_ != SupervisorMode::kGradient || !objective_) {
    d.event = SupervisorEvent::kPlanFailed;
    d.to = mode_;
    d.reason = "a plan outcome while not waiting for one: discarded";
    return d;
  }
  if (outcome.result != PlanResult::kSuccess) {
    d.event = SupervisorEvent::kPlanFailed;
    d.to = mode_;
    d.reason = fmt::format(
        "stall at goal error {:.4g}; {} failed after {:.3f} s: {}{} (attempt "
        "{} of {}; the gradient law stays)",
        d.goal_error, outcome.planner, outcome.time_spent, to_string(outcome.result),
        outcome.reason.empty() ? "" : ": " + outcome.reason, attempts_, options_.max_attempts);
    return d;
  }
  d.event = SupervisorEvent::kStallPlanned;
  mode_ = SupervisorMode::kTracking;
  d.to = mode_;
  d.reason = fmt::format(
      "stall at goal error {:.4g}; {} planned {} waypoints ({:.3f} rad, {:.3f} s of motion) in "
      "{:.3f} s: the tracking law follows it",
      d.goal_error, outcome.planner, outcome.num_waypoints, outcome.path_length,
      outcome.trajectory_duration, outcome.time_spent);
  return d;
}

std::optional<SupervisorDecision> Supervisor::on_state(const Eigen::VectorXd& q, double time_left) {
  if (mode_ != SupervisorMode::kTracking) return std::nullopt;
  const double e = goal_error(q);
  const bool near = std::isfinite(e) && e < options_.handback_distance;
  const bool ended = time_left <= -options_.settle_time;
  if (!near && !ended) return std::nullopt;
  SupervisorDecision d;
  d.event = SupervisorEvent::kNearGoal;
  d.from = mode_;
  mode_ = SupervisorMode::kGradient;
  d.to = mode_;
  d.goal_error = e;
  d.reason =
      near ? fmt::format("goal error {:.4g} < handback_distance {}: the gradient law finishes", e,
                         options_.handback_distance)
           : fmt::format(
                 "the trajectory ended {:.3f} s ago at goal error {:.4g} (handback "
                 "distance {}): the gradient law finishes",
                 -time_left, e, options_.handback_distance);
  // attempts_ is not reset: a stall after the hand-back counts against the same budget, so
  // that a goal the gradient law cannot reach ends in kStallIgnored, not in a loop of plans.
  return d;
}

std::vector<TrajectoryKnot> rest_then_follow(const std::vector<TrajectoryKnot>& plan, double hold) {
  std::vector<TrajectoryKnot> held;
  held.reserve(plan.size() + 1);
  if (!plan.empty() && hold > 0.0) {
    TrajectoryKnot rest = plan.front();
    rest.t = 0.0;
    rest.qd.setZero();
    rest.qdd.setZero();
    held.push_back(std::move(rest));
  }
  for (TrajectoryKnot k : plan) {
    k.t += hold;
    held.push_back(std::move(k));
  }
  return held;
}

}  // namespace arm::planner
