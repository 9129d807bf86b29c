// The planner's objective methods (planner_request_t.method "objective" and "navigation"): the
// task objective a request asks for, built from its goal, obstacles and named parameters. Pure:
// the arm-planner node publishes the result.
//
//   "objective"  eq. 19 towards the goal, plus Khatib's potential (and/or the inverse-square
//                one) on every control point of the arm for each obstacle, plus an optional
//                joint-limit barrier and, for GOAL_JOINT_AND_TASK_POSITION, a posture term;
//   "navigation" a Rimon-Koditschek navigation function of the tool point in the sphere world
//                of the request's obstacles (check_navigation() must grant its guarantee).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "arm/model/model.hpp"
#include "arm/planner/objective_wire.hpp"
#include "arm/task/objective.hpp"
#include "arm_msgs/planner_request_t.hpp"

namespace arm::planner {

/// One named parameter of an objective method.
struct MethodParameter {
  std::string name, unit;
  double default_value = 0.0, lower = 0.0, upper = 0.0;
  std::string description;
};

/// The parameters `method` takes ("objective" or "navigation"); empty for other methods.
std::vector<MethodParameter> objective_method_parameters(const std::string& method);

/// True for the methods this file builds.
bool is_objective_method(const std::string& method);

struct RequestObjective {
  std::optional<task::Objective> objective;  ///< id 0, version 0: the node numbers it
  wire::FieldError error;                    ///< when there is none: what is wrong in the request
  std::string note;  ///< what was chosen (e.g. the kappa used), for the status
};

/// Builds the objective `request` asks for on `model`. `q_now` is the newest measured state, used
/// only to check that the start is free (a navigation function is not defined inside an
/// obstacle); it may be empty.
RequestObjective objective_for_request(const arm_msgs::planner_request_t& request,
                                       const model::Model& model, const Eigen::VectorXd& q_now);

}  // namespace arm::planner
