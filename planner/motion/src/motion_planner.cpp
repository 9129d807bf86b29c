// The planning pipeline: check the request, resolve the goal (IK for task goals), plan with
// OMPL, simplify, re-check, time-parameterize.
#include "arm/planner/motion_planner.hpp"

#include <fmt/format.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/util/Console.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "arm/planner/ik.hpp"
#include "arm/planner/ompl_support.hpp"
#include "arm/planner/planner_registry.hpp"

namespace arm::planner {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// OMPL's ParamSet takes strings; integral values are written without a decimal point so that
// integer and boolean parameters parse.
std::string param_text(double value) {
  if (std::nearbyint(value) == value && std::abs(value) < 1e15) {
    return fmt::format("{}", static_cast<long long>(value));
  }
  return fmt::format("{:.17g}", value);
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

}  // namespace

const char* to_string(PlanResult result) {
  switch (result) {
    case PlanResult::kSuccess:
      return "success";
    case PlanResult::kStartInCollision:
      return "start in collision";
    case PlanResult::kGoalInCollision:
      return "goal in collision";
    case PlanResult::kGoalUnreachable:
      return "goal unreachable";
    case PlanResult::kTimeout:
      return "timeout";
    case PlanResult::kInvalidRequest:
      return "invalid request";
  }
  return "unknown";
}

Eigen::VectorXd panda_acceleration_limits() {
  Eigen::VectorXd limits(7);
  limits << 15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0;
  return limits;
}

MotionPlanner::MotionPlanner(const model::Model& model, MotionPlannerOptions options)
    : model_(model), options_(std::move(options)), checker_(model_, options_.collision) {
  const int n = model_.dof();
  if (options_.acceleration_limits.size() == 0) {
    acceleration_ = Eigen::VectorXd::Constant(n, options_.default_acceleration_limit);
  } else if (options_.acceleration_limits.size() == n) {
    acceleration_ = options_.acceleration_limits;
  } else {
    throw std::invalid_argument(fmt::format("{} acceleration limits for {} joints",
                                            options_.acceleration_limits.size(), n));
  }
  if (!(acceleration_.array() > 0.0).all() || !acceleration_.allFinite()) {
    throw std::invalid_argument("acceleration limits must be finite and > 0");
  }
  if (!(options_.knot_interval >= 0.0) || !std::isfinite(options_.knot_interval)) {
    throw std::invalid_argument(
        fmt::format("knot interval must be >= 0 s (0 = off), got {}", options_.knot_interval));
  }
  if (options_.quiet_ompl) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
}

Eigen::VectorXd MotionPlanner::velocity_limits() const {
  Eigen::VectorXd v(model_.dof());
  for (int i = 0; i < model_.dof(); ++i) {
    const double limit = model_.bodies[static_cast<std::size_t>(i)].joint.velocity_limit;
    v[i] = std::isfinite(limit) && limit > 0.0 ? limit : options_.default_velocity_limit;
  }
  return v;
}

PlanOutcome MotionPlanner::plan(const PlanRequest& request) {
  const auto start_time = Clock::now();
  try {
    return plan_unguarded(request);
  } catch (const std::exception& e) {
    // Every refusal the request deserves is returned above; this only guards against a library
    // (OMPL, Bullet) throwing on something the checks did not foresee.
    PlanOutcome out;
    out.planner = request.planner;
    out.result = PlanResult::kInvalidRequest;
    out.reason = std::string("planning failed: ") + e.what();
    out.time_spent = seconds_since(start_time);
    return out;
  }
}

PlanOutcome MotionPlanner::plan_unguarded(const PlanRequest& request) {
  const auto start_time = Clock::now();
  PlanOutcome out;
  out.planner = request.planner;
  auto finish = [&](PlanResult result, std::string reason) -> PlanOutcome {
    out.result = result;
    out.reason = std::move(reason);
    out.time_spent = seconds_since(start_time);
    return std::move(out);
  };
  const int n = model_.dof();

  // ---- the request itself ----
  const PlannerInfo* info = find_planner(request.planner);
  if (info == nullptr) {
    return finish(PlanResult::kInvalidRequest,
                  fmt::format("unknown planner '{}'; known planners: {}", request.planner,
                              known_planner_list()));
  }
  if (!(std::isfinite(request.time_limit) && request.time_limit > 0.0)) {
    return finish(PlanResult::kInvalidRequest,
                  fmt::format("time_limit must be finite and > 0, got {}", request.time_limit));
  }
  if (request.q_start.size() != n || !request.q_start.allFinite()) {
    return finish(
        PlanResult::kInvalidRequest,
        fmt::format("q_start must have {} finite values, got {}", n, request.q_start.size()));
  }
  // Pipeline parameters first; the rest must be the planner's.
  double optimize_time = 0.0, simplify = 1.0, simplify_time = 0.5, velocity_scale = 1.0,
         acceleration_scale = 1.0, acceleration_limit = 0.0, ik_restarts = 50.0, ik_seed = 1.0;
  std::vector<std::pair<std::string, double>> planner_params;
  for (const auto& [name, value] : request.params) {
    const PipelineParameter* p = find_pipeline_parameter(name);
    if (p == nullptr) {
      planner_params.emplace_back(name, value);
      continue;
    }
    if (!(std::isfinite(value) && value >= p->min && value <= p->max)) {
      return finish(PlanResult::kInvalidRequest,
                    fmt::format("parameter '{}' [{}] must be in [{}, {}], got {}", name, p->unit,
                                p->min, p->max, value));
    }
    if (name == "optimize_time") optimize_time = value;
    if (name == "simplify") simplify = value;
    if (name == "simplify_time") simplify_time = value;
    if (name == "velocity_scale") velocity_scale = value;
    if (name == "acceleration_scale") acceleration_scale = value;
    if (name == "acceleration_limit") acceleration_limit = value;
    if (name == "ik_restarts") ik_restarts = value;
    if (name == "ik_seed") ik_seed = value;
  }
  try {
    checker_.set_obstacles(request.obstacles);
  } catch (const std::invalid_argument& e) {
    return finish(PlanResult::kInvalidRequest, e.what());
  }

  // Seed before any OMPL object exists, so that every generator of this query is derived
  // from the RNG seed.
  if (request.seed != 0) seed_ompl(request.seed);
  const ob::SpaceInformationPtr si = make_space_information(checker_);
  const ob::PlannerPtr planner = make_planner(request.planner, si);
  for (const auto& [name, value] : planner_params) {
    if (!planner->params().hasParam(name)) {
      std::vector<std::string> pipeline;
      for (const auto& p : pipeline_parameters()) pipeline.push_back(p.name);
      return finish(PlanResult::kInvalidRequest,
                    fmt::format("unknown parameter '{}' for {}; its parameters: {}; pipeline "
                                "parameters: {}",
                                name, request.planner, join(planner_parameter_names(*planner)),
                                join(pipeline)));
    }
    if (!planner->params().setParam(name, param_text(value))) {
      return finish(PlanResult::kInvalidRequest,
                    fmt::format("{} refused the value {} for parameter '{}'", request.planner,
                                param_text(value), name));
    }
  }

  // ---- start ----
  if (auto bad = checker_.limit_violation(request.q_start, 1e-6)) {
    return finish(PlanResult::kInvalidRequest, "start outside the joint limits: " + *bad);
  }
  Eigen::VectorXd q_start = request.q_start;
  for (int i = 0; i < n; ++i) {
    const auto& joint = model_.bodies[static_cast<std::size_t>(i)].joint;
    q_start[i] = std::clamp(q_start[i], joint.lower, joint.upper);
  }
  if (auto hit = checker_.first_collision(q_start)) {
    return finish(PlanResult::kStartInCollision,
                  fmt::format("the start configuration collides: {} with {} (margin {} m)",
                              hit->first, hit->second, checker_.margin()));
  }

  // ---- goal ----
  Eigen::VectorXd q_goal;
  switch (request.goal_kind) {
    case task::GoalKind::kJoint: {
      if (request.q_goal.size() != n || !request.q_goal.allFinite()) {
        return finish(
            PlanResult::kInvalidRequest,
            fmt::format("q_goal must have {} finite values, got {}", n, request.q_goal.size()));
      }
      if (auto bad = checker_.limit_violation(request.q_goal)) {
        return finish(PlanResult::kGoalUnreachable, "goal outside the joint limits: " + *bad);
      }
      q_goal = request.q_goal;
      if (auto hit = checker_.first_collision(q_goal)) {
        return finish(PlanResult::kGoalInCollision,
                      fmt::format("the goal configuration collides: {} with {} (margin {} m)",
                                  hit->first, hit->second, checker_.margin()));
      }
      break;
    }
    case task::GoalKind::kTaskPosition:
    case task::GoalKind::kTaskPose:
    case task::GoalKind::kJointAndTaskPosition: {
      TaskGoal goal;
      if (!request.tool_link.empty()) {
        try {
          goal.frame = model_.frame_index(request.tool_link);
        } catch (const std::exception& e) {
          return finish(PlanResult::kInvalidRequest, e.what());
        }
      }
      goal.point = request.tool_point;
      goal.position = request.goal_position;
      if (!goal.point.allFinite() || !goal.position.allFinite()) {
        return finish(PlanResult::kInvalidRequest, "goal_position and tool_point must be finite");
      }
      if (request.goal_kind == task::GoalKind::kTaskPose) {
        const double norm = request.goal_orientation.norm();
        if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-3) {
          return finish(PlanResult::kInvalidRequest,
                        fmt::format("goal_quaternion must have unit norm, got {}", norm));
        }
        goal.orientation = request.goal_orientation;
      }
      Eigen::VectorXd initial_guess = q_start;
      if (request.goal_kind == task::GoalKind::kJointAndTaskPosition) {
        if (request.q_goal.size() != n || !request.q_goal.allFinite()) {
          return finish(
              PlanResult::kInvalidRequest,
              fmt::format("q_goal (the IK's initial guess) must have {} finite values", n));
        }
        initial_guess = request.q_goal;
      }
      IkOptions ik;
      ik.restarts = static_cast<int>(ik_restarts);
      ik.seed = static_cast<std::uint32_t>(ik_seed);
      const IkResult solution = solve_ik(model_, checker_, goal, initial_guess, ik);
      if (solution.status == IkStatus::kAllCollide) {
        return finish(PlanResult::kGoalInCollision, "task goal: " + solution.reason);
      }
      if (solution.status == IkStatus::kUnreachable) {
        return finish(PlanResult::kGoalUnreachable, "task goal: " + solution.reason);
      }
      q_goal = solution.q;
      break;
    }
    default:
      return finish(PlanResult::kInvalidRequest,
                    fmt::format("unknown goal kind {}", static_cast<int>(request.goal_kind)));
  }
  out.q_goal = q_goal;

  // ---- plan ----
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start_state(si->getStateSpace()), goal_state(si->getStateSpace());
  from_eigen(q_start, start_state.get());
  from_eigen(q_goal, goal_state.get());
  pdef->setStartAndGoalStates(start_state, goal_state);
  // An infinite cost threshold is satisfied by the first solution: asymptotically optimal
  // planners return then; "optimize_time" re-runs them with a threshold no path meets.
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
  pdef->setOptimizationObjective(objective);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const auto plan_start = Clock::now();
  planner->solve(ob::timedPlannerTerminationCondition(request.time_limit));
  if (info->asymptotically_optimal && optimize_time > 0.0 && pdef->hasExactSolution()) {
    const double remaining = request.time_limit - seconds_since(plan_start);
    if (remaining > 0.0) {
      objective->setCostThreshold(ob::Cost(0.0));
      planner->solve(ob::timedPlannerTerminationCondition(std::min(optimize_time, remaining)));
    }
  }
  out.planning_time = seconds_since(plan_start);
  if (!pdef->hasExactSolution()) {
    return finish(PlanResult::kTimeout,
                  fmt::format("{} found no collision-free path within the time limit of {} s",
                              request.planner, request.time_limit));
  }
  auto solution = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  if (!solution) {
    return finish(PlanResult::kTimeout, "the planner returned no geometric path");
  }
  og::PathGeometric path(*solution);
  out.raw_waypoints = static_cast<int>(path.getStateCount());
  auto to_waypoints = [&](const og::PathGeometric& p) {
    std::vector<Eigen::VectorXd> waypoints(p.getStateCount(), Eigen::VectorXd(n));
    for (std::size_t k = 0; k < p.getStateCount(); ++k) {
      to_eigen(p.getState(static_cast<unsigned int>(k)), waypoints[k]);
    }
    return waypoints;
  };
  const std::vector<Eigen::VectorXd> raw = to_waypoints(path);

  // ---- simplify (shortcuts and vertex reduction only: OMPL's simplify() would add a B-spline
  // smoothing that multiplies the vertices, each of which the trajectory stops at) ----
  const auto simplify_start = Clock::now();
  if (simplify > 0.5 && path.getStateCount() > 2) {
    og::PathSimplifier simplifier(si);
    const auto ptc = ob::timedPlannerTerminationCondition(simplify_time);
    bool more = true;
    for (int round = 0; round < 10 && more && !ptc; ++round) {
      more = simplifier.reduceVertices(path);
      if (!ptc) more = simplifier.shortcutPath(path) || more;
      if (!ptc) more = simplifier.collapseCloseVertices(path) || more;
    }
  }
  out.simplification_time = seconds_since(simplify_start);
  std::vector<Eigen::VectorXd> waypoints = to_waypoints(path);
  // Re-check every segment with the certified motion check (the planners and the simplifier
  // used it too, so this only guards against a planner that skips checks).
  auto valid = [&](const std::vector<Eigen::VectorXd>& w) {
    if (!checker_.is_valid(w.front())) return false;
    for (std::size_t k = 1; k < w.size(); ++k) {
      if (!checker_.motion_valid(w[k - 1], w[k])) return false;
    }
    return true;
  };
  if (!valid(waypoints)) {
    waypoints = raw;
    if (!valid(waypoints)) {
      return finish(
          PlanResult::kTimeout,
          fmt::format("the path {} returned failed the validity re-check", request.planner));
    }
  }
  out.path = waypoints;
  out.num_waypoints = static_cast<int>(waypoints.size());
  out.path_length = path_length(waypoints);

  // ---- time parameterization ----
  const Eigen::VectorXd v = velocity_limits() * velocity_scale;
  const Eigen::VectorXd a =
      (acceleration_limit > 0.0 ? Eigen::VectorXd::Constant(n, acceleration_limit)
                                : acceleration_) *
      acceleration_scale;
  out.trajectory = parameterize_trapezoidal(waypoints, v, a);
  if (options_.knot_interval > 0.0) {
    try {
      out.trajectory = densify(out.trajectory, options_.knot_interval);
    } catch (const std::invalid_argument& e) {
      return finish(PlanResult::kInvalidRequest, e.what());
    }
  }
  out.trajectory_duration = trajectory_duration(out.trajectory);
  return finish(PlanResult::kSuccess, "");
}

}  // namespace arm::planner
