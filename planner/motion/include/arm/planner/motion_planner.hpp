// Joint-space motion planning: a request (start, joint or task goal, obstacles, an OMPL planner
// by name with named parameters, a time limit, a seed) in; a result code with the collision-free
// path and its time parameterization (knots for INTERP_CUBIC) out. Pure: no bus. The node
// converts planner_request_t / plan_status_t / reference_trajectory_t to and from these types.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "arm/model/model.hpp"
#include "arm/planner/collision_checker.hpp"
#include "arm/planner/time_parameterization.hpp"
#include "arm/task/objective.hpp"
#include "arm/task/obstacle.hpp"

namespace arm::planner {

/// Same values and meanings as plan_status_t's RESULT_* codes.
enum class PlanResult : int {
  kSuccess = 1,
  kStartInCollision = 2,
  kGoalInCollision = 3,
  kGoalUnreachable = 4,
  kTimeout = 5,
  kInvalidRequest = 6,
};
/// "success", "start in collision", ...
const char* to_string(PlanResult result);

// GoalKind (objective.hpp): the codes of planner_request_t's GOAL_*; kNone is refused.
struct PlanRequest {
  std::string planner = "RRTConnect";  ///< planner_registry.hpp
  Eigen::VectorXd q_start;             ///< [rad]
  task::GoalKind goal_kind = task::GoalKind::kJoint;
  Eigen::VectorXd q_goal;                                   ///< [rad]
  Eigen::Vector3d goal_position = Eigen::Vector3d::Zero();  ///< [m] base frame
  Eigen::Quaterniond goal_orientation = Eigen::Quaterniond::Identity();
  std::string tool_link;                                 ///< frame name; "": end effector
  Eigen::Vector3d tool_point = Eigen::Vector3d::Zero();  ///< [m] in tool_link's frame
  std::vector<task::Obstacle> obstacles;                 ///< replace the checker's obstacles
  /// Named parameters: the pipeline's (planner_registry.hpp) or the planner's OMPL ParamSet
  /// (e.g. "range" [rad] of RRTConnect). Unknown names are refused.
  std::vector<std::pair<std::string, double>> params;
  double time_limit = 1.0;  ///< [s] wall-time budget of the planner (> 0)
  /// Seeds OMPL's global generator before the query (ompl::RNG::setSeed is process-wide: two
  /// planners in one process share it); 0 leaves it alone.
  std::uint32_t seed = 0;
};

struct PlanOutcome {
  PlanResult result = PlanResult::kInvalidRequest;
  std::string reason;  ///< names what failed; "" on plain success
  std::string planner;
  double time_spent =
      0.0;  ///< [s] wall time of plan(): checks, IK, planning, simplification, timing
  double planning_time = 0.0;                                     ///< [s] the OMPL solve alone
  double simplification_time = 0.0;                               ///< [s]
  double path_length = std::numeric_limits<double>::quiet_NaN();  ///< [rad] simplified path
  double trajectory_duration = std::numeric_limits<double>::quiet_NaN();  ///< [s]
  int num_waypoints = 0;   ///< path vertices after simplification
  int raw_waypoints = 0;   ///< path vertices as the planner returned them
  Eigen::VectorXd q_goal;  ///< the joint goal (IK result for task goals)
  std::vector<Eigen::VectorXd> path;
  std::vector<TrajectoryKnot> trajectory;  ///< knots for INTERP_CUBIC
};

struct MotionPlannerOptions {
  CollisionCheckerOptions collision;  ///< margin 1 cm by default
  /// [rad/s^2] per joint; empty: default_acceleration_limit for every joint. Robot files carry
  /// none; panda_acceleration_limits() gives Franka's published ones.
  Eigen::VectorXd acceleration_limits;
  double default_acceleration_limit = 5.0;  ///< [rad/s^2] assumed, see docs
  double default_velocity_limit = 1.0;      ///< [rad/s] for joints whose model has none; assumed
  /// [s] also a knot every knot_interval of the plan's time (densify()); 0 = knots only at the
  /// phase boundaries. The profile is the same either way; denser knots only make the message
  /// larger (a receiver that samples between knots gets the same reference).
  double knot_interval = 0.0;
  bool quiet_ompl = true;  ///< sets OMPL's (process-wide) log level to warnings
};

/// Franka's "Limits for Panda" ddq_max [rad/s^2] (FCI documentation; libfranka's
/// kMaxJointAcceleration): 15, 7.5, 10, 12.5, 15, 20, 20.
Eigen::VectorXd panda_acceleration_limits();

/// One planner per thread (it owns a CollisionChecker); OMPL's seed is process-wide.
class MotionPlanner {
 public:
  explicit MotionPlanner(const model::Model& model, MotionPlannerOptions options = {});

  /// Never throws for a bad request: returns kInvalidRequest with the reason.
  PlanOutcome plan(const PlanRequest& request);

  [[nodiscard]] CollisionChecker& checker() { return checker_; }
  [[nodiscard]] const model::Model& model() const { return model_; }
  /// [rad/s], [rad/s^2] limits the trajectory uses with default scales.
  [[nodiscard]] Eigen::VectorXd velocity_limits() const;
  [[nodiscard]] const Eigen::VectorXd& acceleration_limits() const { return acceleration_; }

 private:
  PlanOutcome plan_unguarded(const PlanRequest& request);

  model::Model model_;
  MotionPlannerOptions options_;
  CollisionChecker checker_;
  Eigen::VectorXd acceleration_;
};

}  // namespace arm::planner
