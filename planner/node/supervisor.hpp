// The supervisor: the "higher planning level" that Koditschek (1987), sec. 4.2.2, leaves
// open. A gradient
// law (eqs. 21-22) descends a task objective, but a summed objective can hold the arm at a
// stall point (a local minimum, a saddle, a singularity) away from the goal. When the
// controller reports such a stall for the objective in force, the supervisor asks the motion
// planner (OMPL) for a collision-free path from the stalled configuration to the objective's
// goal, among the objective's obstacles; the node publishes it as a reference trajectory and
// selects the tracking law (the servo path). When the tracked arm comes within
// `handback_distance` of the goal, or the trajectory has ended and `settle_time` has passed, the
// supervisor hands back to the gradient law (the task-encoding path), which finishes the task
// on the objective itself: near its goal the objective has no spurious minimum to stall in.
//
// Pure: no bus. The node (planner_node.cpp) feeds it the task, the stalls, the plan outcomes
// and the states, runs the plans it asks for, and publishes each decision on <prefix>/SUPERVISOR
// (supervisor_event_t) with the hot-swap it causes.
//
//   Supervisor sup(model, options);
//   sup.on_task(objective);                    // -> kTask, mode gradient
//   auto ask = sup.on_stall(stall);            // a PlanRequest, or a kStallIgnored decision
//   SupervisorDecision d = sup.on_plan(motion.plan(request));   // kStallPlanned or kPlanFailed
//   if (auto back = sup.on_state(q, time_left)) ...            // kNearGoal: mode gradient
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "arm/model/model.hpp"
#include "arm/planner/motion_planner.hpp"
#include "arm/task/objective.hpp"

namespace arm::planner {

/// Configuration (the scenario's planner.supervisor section, arm-planner's --supervise options).
struct SupervisorOptions {
  bool enabled = false;
  std::string planner = "RRTConnect";                  ///< planner_registry.hpp name
  std::vector<std::pair<std::string, double>> params;  ///< its named parameters
  double time_limit = 1.0;                             ///< [s] wall-time budget of each plan (> 0)
  /// [m | rad] goal error (task goal: |y - y_d|, joint goal: |q - q_goal|) below which the
  /// tracking law hands back to the gradient law (> 0)
  double handback_distance = 0.02;
  /// [s] after the trajectory's end, hand back even if the goal error is still larger (the
  /// tracking law holds the last knot; the gradient law finishes from there) (>= 0)
  double settle_time = 0.5;
  /// [s] the planned trajectory rests at its start this long after receipt, so that the tracking
  /// law, selected once the controller's status shows the trajectory held, takes over with the
  /// reference where the arm is (>= 0)
  double tracking_hold = 0.3;
  /// [s] of state time after which a hand-over (trajectory or selection) that does not show in
  /// the controller's status is sent again (> 0)
  double reselect_period = 0.5;
  int max_attempts = 3;  ///< plans per objective version; later stalls are ignored (>= 1)
  int reselects = 5;     ///< repetitions per hand-over over a lossy bus (>= 0)
};

/// Same values as supervisor_event_t's MODE_*.
enum class SupervisorMode : int { kIdle = 0, kGradient = 1, kTracking = 2 };
/// Same values as supervisor_event_t's EVENT_*.
enum class SupervisorEvent : int {
  kTask = 1,
  kStallPlanned = 2,
  kPlanFailed = 3,
  kNearGoal = 4,
  kStallIgnored = 5,
};

/// "idle", "gradient", "tracking".
const char* to_string(SupervisorMode mode);
/// "task", "stall_planned", "plan_failed", "near_goal", "stall_ignored".
const char* to_string(SupervisorEvent event);

struct SupervisorDecision {
  SupervisorEvent event = SupervisorEvent::kTask;
  SupervisorMode from = SupervisorMode::kIdle;
  SupervisorMode to = SupervisorMode::kIdle;
  std::string reason;
  double goal_error = 0.0;  ///< [m | rad] at the decision; NaN if unknown
  /// Whether the node must select a law: the gradient law (to == kGradient) or the tracking
  /// law (to == kTracking).
  [[nodiscard]] bool hands_over() const {
    return event == SupervisorEvent::kTask || event == SupervisorEvent::kStallPlanned ||
           event == SupervisorEvent::kNearGoal;
  }
};

/// What the supervisor needs of a stall_event_t.
struct StallReport {
  std::int64_t objective_id = 0;
  int objective_version = -1;
  Eigen::VectorXd q;   ///< [rad] where the arm stalled
  std::string reason;  ///< the controller's text
};

class Supervisor {
 public:
  /// Throws std::invalid_argument naming the option that is out of range or the planner that
  /// does not exist.
  Supervisor(const model::Model& model, SupervisorOptions options);

  [[nodiscard]] SupervisorMode mode() const { return mode_; }
  [[nodiscard]] const SupervisorOptions& options() const { return options_; }
  /// The objective supervised (null in kIdle).
  [[nodiscard]] const std::optional<task::Objective>& objective() const { return objective_; }
  /// [m | rad] the objective's goal error at q; NaN without an objective or goal.
  [[nodiscard]] double goal_error(const Eigen::VectorXd& q);

  /// A new task objective is in force (the gradient law follows it). Mode: gradient. An
  /// objective without a goal cannot be planned to: the supervisor stays idle.
  SupervisorDecision on_task(const task::Objective& objective, const Eigen::VectorXd& q);
  /// Someone else took over (an OMPL request from a user): the supervisor goes idle.
  void on_manual_override() {
    mode_ = SupervisorMode::kIdle;
    objective_.reset();
  }
  /// A stall: a request to plan from the stall to the goal (the supervisor then waits for
  /// on_plan), or a kStallIgnored decision saying why not.
  std::variant<PlanRequest, SupervisorDecision> on_stall(const StallReport& stall);
  /// The outcome of the requested plan: kStallPlanned (mode tracking) or kPlanFailed (mode
  /// gradient).
  SupervisorDecision on_plan(const PlanOutcome& outcome, const Eigen::VectorXd& q);
  /// Every state while tracking: kNearGoal when the goal error is below handback_distance or
  /// the trajectory ended (time_left <= -settle_time) [s].
  std::optional<SupervisorDecision> on_state(const Eigen::VectorXd& q, double time_left);

 private:
  model::Model model_;
  SupervisorOptions options_;
  SupervisorMode mode_ = SupervisorMode::kIdle;
  std::optional<task::Objective> objective_;
  std::optional<task::ObjectiveData> data_;
  int attempts_ = 0;
  bool planning_ = false;
  std::string tool_frame_;
  Eigen::Vector3d tool_offset_ = Eigen::Vector3d::Zero();
};

/// The plan as the supervisor hands it to the tracking law: at rest at its first knot for `hold`
/// seconds after receipt (zero velocity and acceleration), then the plan shifted by `hold`; with
/// hold = 0 the plan itself (a rest knot would repeat t = 0, which the controller refuses).
std::vector<TrajectoryKnot> rest_then_follow(const std::vector<TrajectoryKnot>& plan, double hold);

}  // namespace arm::planner
