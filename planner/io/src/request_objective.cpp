#include "arm/planner/request_objective.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "arm_msgs/refusal_t.hpp"

namespace arm::planner {
namespace {

using arm_msgs::planner_request_t;
using arm_msgs::refusal_t;

RequestObjective fail(int code, std::string field, std::string text) {
  RequestObjective r;
  r.error = {code, std::move(field), std::move(text)};
  return r;
}

bool finite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

}  // namespace

bool is_objective_method(const std::string& method) {
  return method == "objective" || method == "navigation";
}

std::vector<MethodParameter> objective_method_parameters(const std::string& method) {
  if (method == "objective") {
    return {
        {"goal_weight", "J/m^2 (task) or J/rad^2 (joint)", 50.0, 0.0, 1e6,
         "eq. 19 weight of the goal term"},
        {"firas_weight", "J m^2", 0.05, 0.0, 1e3, "Khatib potential per obstacle (0 = none)"},
        {"firas_influence", "m", 0.15, 1e-4, 10.0, "its influence distance rho0"},
        {"firas_rho_min", "m", 0.002, 1e-6, 1.0, "its saturation distance rho_min (< rho0)"},
        {"newton_weight", "J m^2", 0.0, 0.0, 1e3,
         "inverse-square potential per obstacle (sec. 4.1.1; 0 = none)"},
        {"newton_softening", "m", 0.0, 0.0, 1.0, "its softening length a"},
        {"arm_points", "-", 1.0, 0.0, 1.0,
         "1: obstacle terms on every control point of the arm; 0: on the tool point only"},
        {"joint_limit_weight", "J rad^2", 0.0, 0.0, 1e3, "joint-limit barrier (0 = none)"},
        {"joint_limit_influence", "rad", 0.2, 1e-4, 3.0, "its influence distance"},
        {"posture_weight", "J/rad^2", 0.1, 0.0, 1e6,
         "GOAL_JOINT_AND_TASK_POSITION: weight of the joint-space posture term"},
    };
  }
  if (method == "navigation") {
    return {
        {"weight", "J", 100.0, 0.0, 1e6, "the navigation function's weight (phi is in [0, 1))"},
        {"kappa", "-", 0.0, 0.0, 1e4,
         "tuning exponent (>= 1); 0 = the sufficient value check_navigation() finds"},
        {"workspace_radius", "m", 1.0, 1e-3, 100.0, "radius r0 of the workspace sphere"},
        {"workspace_center_x", "m", 0.0, -100.0, 100.0, "workspace sphere centre, base frame"},
        {"workspace_center_y", "m", 0.0, -100.0, 100.0, ""},
        {"workspace_center_z", "m", 0.0, -100.0, 100.0, ""},
        {"allow_unguaranteed", "-", 0.0, 0.0, 1.0,
         "1: publish even where check_navigation() grants no guarantee (the status says so)"},
    };
  }
  return {};
}

RequestObjective objective_for_request(const planner_request_t& m, const model::Model& model,
                                       const Eigen::VectorXd& q_now) {
  const int n = model.dof();
  // Named parameters: known, finite, in range; defaults for the rest.
  const std::vector<MethodParameter> specs = objective_method_parameters(m.method);
  if (specs.empty()) {
    return fail(refusal_t::REASON_UNKNOWN_NAME, "method",
                fmt::format("'{}' is not an objective method", m.method));
  }
  std::map<std::string, double> p;
  for (const auto& s : specs) p[s.name] = s.default_value;
  for (int i = 0; i < m.num_params; ++i) {
    const std::string& name = m.param_names[static_cast<std::size_t>(i)];
    const double v = m.param_values[static_cast<std::size_t>(i)];
    const MethodParameter* spec = nullptr;
    for (const auto& s : specs) spec = s.name == name ? &s : spec;
    if (spec == nullptr) {
      std::string known;
      for (const auto& s : specs) known += (known.empty() ? "" : ", ") + s.name;
      return fail(refusal_t::REASON_UNKNOWN_NAME, fmt::format("param_names[{}]", i),
                  fmt::format("method '{}' has no parameter '{}'; its parameters: {}", m.method,
                              name, known));
    }
    if (!std::isfinite(v) || v < spec->lower || v > spec->upper) {
      return fail(refusal_t::REASON_OUT_OF_RANGE, fmt::format("param_values[{}]", i),
                  fmt::format("{} = {} is outside [{}, {}] {}", name, v, spec->lower, spec->upper,
                              spec->unit));
    }
    p[name] = v;
  }
  // Goal.
  if (m.goal_kind < planner_request_t::GOAL_JOINT ||
      m.goal_kind > planner_request_t::GOAL_JOINT_AND_TASK_POSITION) {
    return fail(refusal_t::REASON_UNKNOWN_CODE, "goal_kind",
                fmt::format("code {} (a request needs a goal)", m.goal_kind));
  }
  if (m.goal_kind == planner_request_t::GOAL_TASK_POSE) {
    return fail(refusal_t::REASON_NOT_ALLOWED, "goal_kind",
                "the objective methods steer the tool point's position only; an orientation "
                "goal needs an OMPL method (or GOAL_TASK_POSITION)");
  }
  const bool joint_goal = m.goal_kind == planner_request_t::GOAL_JOINT ||
                          m.goal_kind == planner_request_t::GOAL_JOINT_AND_TASK_POSITION;
  if (m.num_joints != (joint_goal ? n : 0)) {
    return fail(refusal_t::REASON_SIZE_MISMATCH, "num_joints",
                fmt::format("{} goal joints for goal kind {} on robot '{}' ({} joints)",
                            m.num_joints, m.goal_kind, model.name, n));
  }
  if (!finite(m.q_goal.data(), m.num_joints) || !finite(m.goal_position, 3) ||
      !finite(m.tool_point, 3)) {
    return fail(refusal_t::REASON_NOT_FINITE, "goal", "a goal value is NaN or infinite");
  }
  if (m.method == "navigation" && m.goal_kind == planner_request_t::GOAL_JOINT) {
    return fail(refusal_t::REASON_NOT_ALLOWED, "goal_kind",
                "a navigation function is built in task space: give GOAL_TASK_POSITION");
  }
  task::Objective o;
  o.goal_kind = static_cast<task::GoalKind>(m.goal_kind);
  o.q_goal = Eigen::Map<const Eigen::VectorXd>(m.q_goal.data(), m.num_joints);
  o.goal_position = Eigen::Vector3d(m.goal_position[0], m.goal_position[1], m.goal_position[2]);
  try {
    o.tool = task::tool_point(model, m.tool_link,
                              Eigen::Vector3d(m.tool_point[0], m.tool_point[1], m.tool_point[2]));
  } catch (const task::ObjectiveError& e) {
    return fail(refusal_t::REASON_UNKNOWN_NAME, "tool_link", e.what());
  }
  if (auto bad = wire::obstacles_from_messages(m.obstacles, m.num_obstacles, o.obstacles)) {
    RequestObjective r;
    r.error = *bad;
    return r;
  }
  RequestObjective out;
  if (m.method == "objective") {
    if (joint_goal && m.goal_kind == planner_request_t::GOAL_JOINT) {
      o.terms.push_back(
          {task::TermKind::kEndpointQuadratic, task::Space::kJoint, "goal", p["goal_weight"], {}});
    } else {
      o.terms.push_back(
          {task::TermKind::kEndpointQuadratic, task::Space::kTask, "goal", p["goal_weight"], {}});
      if (joint_goal && p["posture_weight"] > 0.0) {
        o.terms.push_back({task::TermKind::kEndpointQuadratic,
                           task::Space::kJoint,
                           "posture",
                           p["posture_weight"],
                           {}});
      }
    }
    const double points = p["arm_points"] >= 0.5 ? 1.0 : 0.0;
    if (!o.obstacles.empty() && p["firas_weight"] > 0.0) {
      o.terms.push_back({task::TermKind::kObstacleFiras,
                         task::Space::kTask,
                         "avoid (Khatib)",
                         p["firas_weight"],
                         {-1.0, p["firas_influence"], p["firas_rho_min"], points}});
    }
    if (!o.obstacles.empty() && p["newton_weight"] > 0.0) {
      o.terms.push_back({task::TermKind::kObstacleNewton,
                         task::Space::kTask,
                         "avoid (inverse square)",
                         p["newton_weight"],
                         {-1.0, p["newton_softening"], points}});
    }
    if (p["joint_limit_weight"] > 0.0) {
      o.terms.push_back({task::TermKind::kJointLimit,
                         task::Space::kJoint,
                         "joint limits",
                         p["joint_limit_weight"],
                         {p["joint_limit_influence"], 0.1 * p["joint_limit_influence"]}});
    }
  } else {
    o.terms.push_back(
        {task::TermKind::kNavigation,
         task::Space::kTask,
         "navigation",
         p["weight"],
         {p["kappa"] >= 1.0 ? p["kappa"] : 1.0, p["workspace_radius"], p["workspace_center_x"],
          p["workspace_center_y"], p["workspace_center_z"]}});
    task::NavigationCheck check = task::check_navigation(o, model);
    if (p["kappa"] < 1.0 && !check.guaranteed && std::isfinite(check.kappa_sufficient)) {
      o.terms[0].params[0] = check.kappa_sufficient;  // the kappa the check found sufficient
      check = task::check_navigation(o, model);
    }
    if (!check.guaranteed && p["allow_unguaranteed"] < 0.5) {
      return fail(refusal_t::REASON_NOT_ALLOWED, "obstacles",
                  "no navigation-function guarantee here: " + check.reason +
                      " (allow_unguaranteed = 1 publishes it anyway)");
    }
    out.note =
        check.guaranteed
            ? fmt::format("kappa = {:.4g}: {}", o.terms[0].params[0], check.reason)
            : fmt::format("kappa = {:.4g}, NO guarantee: {}", o.terms[0].params[0], check.reason);
  }
  try {
    validate(o, model);
  } catch (const task::ObjectiveError& e) {
    return fail(refusal_t::REASON_OUT_OF_RANGE, "params", e.what());
  }
  if (q_now.size() == n) {
    task::ObjectiveData data(model, o);
    evaluate(model, o, data, q_now);
    if (!std::isfinite(data.value)) {
      return fail(refusal_t::REASON_INCONSISTENT, "obstacles",
                  "the objective is not finite at the arm's present configuration (the start "
                  "is inside an obstacle or outside the navigation workspace)");
    }
  }
  out.objective = std::move(o);
  return out;
}

}  // namespace arm::planner
