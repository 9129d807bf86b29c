// The arm-planner node: answers <prefix>/PLANNER_REQUEST with <prefix>/PLAN_STATUS and, for an
// executed request, publishes its result for the controller: a task objective on
// <prefix>/ARM_OBJECTIVE (methods "objective" and "navigation", planner/io) and the selection of
// the gradient law, or an OMPL plan (method = a planner name, planner/motion) as a reference
// trajectory on <prefix>/ARM_REFERENCE and the selection of the tracking law, each on
// <prefix>/CONTROLLER_SELECT if another law is active. It follows
// <prefix>/ARM_STATE (the start) and <prefix>/CONTROLLER_STATUS (the active law), and re-sends
// the objective in force every `resend_period` of state time (same version: a receiver that has
// it ignores it, one that missed it or started late gets it). Refusals go to <prefix>/REFUSAL.
// All work happens in LCM handlers, so tests put it on the memq:// instance of the other nodes.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/control_law.hpp"
#include "arm/model/loaders.hpp"
#include "arm/planner/objective.hpp"
#include "arm/planner/time_parameterization.hpp"

namespace arm_msgs {
class planner_request_t;
class plan_status_t;
}  // namespace arm_msgs

namespace lcm {
class LCM;
struct ReceiveBuffer;
class Subscription;
}  // namespace lcm

namespace arm::planner {

class MotionPlanner;

struct PlannerNodeOptions {
  std::string prefix;  ///< channel prefix; "" = the robot's name
  /// The law selected for an executed objective, and its gains (configuration: scenario or
  /// command line).
  std::string gradient_law = "gradient";
  controller::ParameterValues gradient_gains;
  /// The law selected for an executed OMPL plan, and its gains.
  std::string tracking_law = "computed_torque";
  controller::ParameterValues tracking_gains;
  /// [rad/s^2] joint acceleration limit of OMPL trajectories (robot files carry none); 0 = the
  /// motion library's default (5 rad/s^2, assumed)
  double acceleration_limit = 0.0;
  double resend_period = 1.0;  ///< [s] state time between re-sends of the objective; 0 = never
  /// [s] state time between a plan's request and the start of its trajectory (the trajectory
  /// holds its first knot until then, so that it starts at rest wherever the controller is);
  /// also how far ahead of the present a new plan is spliced into a running one.
  double trajectory_lead = 0.1;
  std::int64_t sender_id = 0;  ///< session id; 0 = random
  bool log = true;
  std::string node_name = "arm-planner";
};

struct PlannerNodeCounters {
  std::int64_t requests = 0;              ///< requests answered (any result)
  std::int64_t requests_refused = 0;      ///< answered with a failure result
  std::int64_t objectives_published = 0;  ///< new objective versions
  std::int64_t trajectories_published = 0;
  std::int64_t objective_resends = 0;
  std::int64_t selects_sent = 0;
  std::int64_t inputs_refused = 0;  ///< undecodable or malformed messages
};

class PlannerNode {
 public:
  /// Throws std::invalid_argument for bad options (the message says which).
  PlannerNode(lcm::LCM& lcm, const model::RobotDescription& robot,
              const PlannerNodeOptions& options);
  ~PlannerNode();
  PlannerNode(const PlannerNode&) = delete;
  PlannerNode& operator=(const PlannerNode&) = delete;

  int run();  ///< handles messages until request_stop(); 0, or 3 on a bus failure
  void request_stop() { stop_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] const PlannerNodeCounters& counters() const { return counters_; }
  [[nodiscard]] std::string banner() const;
  [[nodiscard]] std::string summary_line() const;

 private:
  struct Wire;
  void on_request(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_status(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void publish_objective(bool resend);
  void select(const std::string& law, const controller::ParameterValues& gains);
  void plan_motion(const arm_msgs::planner_request_t& m, const Eigen::VectorXd& start,
                   arm_msgs::plan_status_t& status);
  void refuse(const std::string& channel, const char* type, std::int64_t sender, std::int64_t seq,
              int reason, const std::string& field, const std::string& text);
  [[nodiscard]] std::int64_t stamp() const;

  lcm::LCM& lcm_;
  PlannerNodeOptions options_;
  model::RobotDescription robot_;
  std::unique_ptr<Wire> wire_;
  std::unique_ptr<MotionPlanner> motion_;
  std::vector<lcm::Subscription*> subscriptions_;
  std::string ch_request_, ch_status_in_, ch_state_, ch_plan_status_, ch_objective_, ch_select_,
      ch_refusal_;
  PlannerNodeCounters counters_;
  std::int64_t session_ = 0;
  std::int64_t state_utime_ = 0;
  bool lockstep_ = false;
  Eigen::VectorXd q_now_;
  std::string active_law_;
  std::optional<Objective> objective_;       // in force (what ARM_OBJECTIVE carries)
  std::int64_t objective_id_ = 0;            // the planner's one objective id (versions count up)
  int trajectory_version_ = -1;              // of its one trajectory id (1)
  std::vector<TrajectoryKnot> knots_;        // the trajectory in force (as published)
  std::int64_t trajectory_start_utime_ = 0;  // its start_utime (state clock)
  std::int64_t active_trajectory_id_ = 0;    // the controller's, from its status
  std::int64_t active_trajectory_sender_ = 0;
  int objective_version_ = -1;
  std::int64_t last_resend_utime_ = 0;
  std::int64_t plan_status_seq_ = -1, objective_seq_ = -1, select_seq_ = -1, refusal_seq_ = -1;
  std::int64_t select_request_id_ = 0;
  std::atomic<bool> stop_{false};
};

}  // namespace arm::planner
