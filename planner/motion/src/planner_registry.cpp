#include "arm/planner/planner_registry.hpp"

#include <limits>

namespace arm::planner {

const std::vector<PlannerInfo>& known_planners() {
  static const std::vector<PlannerInfo> planners = {
      {"RRTConnect", false, "bidirectional RRT (Kuffner and LaValle 2000)"},
      {"RRT", false, "rapidly-exploring random tree (LaValle 1998)"},
      {"RRTstar", true, "asymptotically optimal RRT (Karaman and Frazzoli 2011)"},
      {"PRM", false, "probabilistic roadmap (Kavraki et al. 1996)"},
      {"PRMstar", true, "asymptotically optimal PRM (Karaman and Frazzoli 2011)"},
      {"LazyPRMstar", true,
       "PRM* that checks edges only on candidate paths (Bohlin and Kavraki 2000)"},
      {"BITstar", true, "batch informed trees (Gammell, Srinivasa and Barfoot 2015)"},
      {"KPIECE1", false, "kinematic interior-exterior cell exploration (Sucan and Kavraki 2009)"},
  };
  return planners;
}

const PlannerInfo* find_planner(std::string_view name) {
  for (const auto& info : known_planners()) {
    if (info.name == name) return &info;
  }
  return nullptr;
}

std::string known_planner_list() {
  std::string out;
  for (const auto& info : known_planners()) {
    if (!out.empty()) out += ", ";
    out += info.name;
  }
  return out;
}

const std::vector<PipelineParameter>& pipeline_parameters() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  static const std::vector<PipelineParameter> parameters = {
      {"optimize_time", "s", 0.0, 0.0, inf,
       "asymptotically optimal planners: time spent improving after the first exact solution "
       "(within time_limit)"},
      {"simplify", "-", 1.0, 0.0, 1.0, "1: shortcut and reduce the path's vertices, 0: keep it"},
      {"simplify_time", "s", 0.5, 0.0, inf, "budget of the path simplification"},
      {"velocity_scale", "-", 1.0, 1e-3, 1.0,
       "fraction of each joint's velocity limit (the model's velocity_limit) the trajectory uses"},
      {"acceleration_scale", "-", 1.0, 1e-3, 1.0,
       "fraction of each joint's acceleration limit the trajectory uses"},
      {"acceleration_limit", "rad/s^2", 0.0, 0.0, inf,
       "if > 0: one acceleration limit for every joint, replacing the planner's per-joint ones"},
      {"ik_restarts", "-", 50.0, 0.0, 10000.0,
       "task goals: random restarts of the inverse kinematics after the initial guess"},
      {"ik_seed", "-", 1.0, 0.0, 4294967295.0, "task goals: seed of the IK restarts"},
  };
  return parameters;
}

const PipelineParameter* find_pipeline_parameter(std::string_view name) {
  for (const auto& p : pipeline_parameters()) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

}  // namespace arm::planner
