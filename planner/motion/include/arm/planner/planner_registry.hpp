// The OMPL planners the motion planner knows by name, and the pipeline's own named parameters.
// OMPL-free: the bus node and armctl can list names without OMPL's headers.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace arm::planner {

struct PlannerInfo {
  std::string name;                     ///< as in planner_request_t.method, e.g. "RRTConnect"
  bool asymptotically_optimal = false;  ///< stops at the first solution plus "optimize_time"
  std::string description;
};

/// Parameters of the pipeline around the planner (the planner's own come from OMPL's ParamSet).
struct PipelineParameter {
  std::string name;
  std::string unit;
  double default_value = 0.0;
  double min = 0.0, max = 0.0;  ///< accepted range, inclusive
  std::string description;
};

/// RRTConnect, RRT, RRTstar, PRM, PRMstar, LazyPRMstar, BITstar, KPIECE1.
const std::vector<PlannerInfo>& known_planners();
/// The entry of that exact (case-sensitive) name, or null.
const PlannerInfo* find_planner(std::string_view name);
/// "RRTConnect, RRT, ..." for error messages.
std::string known_planner_list();

/// optimize_time, simplify, simplify_time, velocity_scale, acceleration_scale,
/// acceleration_limit, ik_restarts, ik_seed.
const std::vector<PipelineParameter>& pipeline_parameters();
const PipelineParameter* find_pipeline_parameter(std::string_view name);

}  // namespace arm::planner
