// The arm-planner node: answers <prefix>/PLANNER_REQUEST with <prefix>/PLAN_STATUS and, for an
// executed request, publishes its result for the controller: a task objective on
// <prefix>/ARM_OBJECTIVE (methods "objective" and "navigation", planner/io) and the selection of
// the gradient law, or an OMPL plan (method = a planner name, planner/motion) as a reference
// trajectory on <prefix>/ARM_REFERENCE and the selection of the tracking law, each on
// <prefix>/CONTROLLER_SELECT if another law is active. It follows
// <prefix>/ARM_STATE (the start) and <prefix>/CONTROLLER_STATUS (the active law), and re-sends
// the objective in force every `resend_period` of state time (same version: a receiver that has
// it ignores it, one that missed it or started late gets it). Refusals go to <prefix>/REFUSAL.
// With a supervisor (options.supervisor.enabled, supervisor.hpp) it also follows
// <prefix>/ARM_STALL: a stall of its objective is planned around with OMPL and tracked, and the
// arm is handed back to the gradient law near the goal; each decision goes out on
// <prefix>/SUPERVISOR. All work happens in LCM handlers (a plan blocks the handler for its
// time), so tests put it on the memq:// instance of the other nodes.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/control_law.hpp"
#include "arm/messages/message_auth.hpp"
#include "arm/model/loaders.hpp"
#include "arm/planner/objective.hpp"
#include "arm/planner/time_parameterization.hpp"
#include "supervisor.hpp"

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

/// A task of a scenario's script: at `at` seconds of sim time (arm_state_t.sim_utime), the
/// planner publishes `objective` and selects the gradient law, as for a request of method
/// "objective" (and its supervisor, if on, watches it).
struct ScheduledTask {
  double at = 0.0;  ///< [s]
  Objective objective;
  std::string origin;  ///< "file.yaml: events[0]", for the log
};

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
  /// [s] a knot every knot_interval along an executed OMPL plan (MotionPlannerOptions::
  /// knot_interval, densify()); 0 = knots only at the phase boundaries. The same profile, a
  /// larger ARM_REFERENCE (180 bytes a knot for 7 joints).
  double knot_interval = 0.0;
  double resend_period = 1.0;  ///< [s] state time between re-sends of the objective; 0 = never
  /// [s] how far ahead of the present a new plan is spliced into a running trajectory (a fresh
  /// trajectory starts when the controller receives it: start_utime 0, since planning takes
  /// wall time while a lockstep simulation in other processes runs on).
  double trajectory_lead = 0.1;
  SupervisorOptions supervisor;      ///< off by default
  std::vector<ScheduledTask> tasks;  ///< in time order
  std::int64_t sender_id = 0;        ///< session id; 0 = random
  bool log = true;
  /// Authentication (off when empty): selections are signed with this key (the controller
  /// refuses unsigned ones when it has the key; arm/messages/message_auth.hpp).
  std::optional<messages::AuthKey> auth_key;
  std::string node_name = "arm-planner";
};

struct PlannerNodeCounters {
  std::int64_t requests = 0;              ///< requests answered (any result)
  std::int64_t requests_refused = 0;      ///< answered with a failure result
  std::int64_t objectives_published = 0;  ///< new objective versions
  std::int64_t trajectories_published = 0;
  std::int64_t objective_resends = 0;
  std::int64_t selects_sent = 0;
  std::int64_t inputs_refused = 0;        ///< undecodable or malformed messages
  std::int64_t stalls_received = 0;       ///< stall_event_t decoded (supervisor on)
  std::int64_t supervisor_events = 0;     ///< supervisor_event_t published
  std::int64_t supervisor_plans = 0;      ///< plans the supervisor ran
  std::int64_t stall_resends = 0;         ///< a stall_event_t seen before (same sender, seq)
  std::int64_t supervisor_resends = 0;    ///< the last supervisor_event_t re-sent
  std::int64_t trajectory_resends = 0;    ///< the trajectory in force re-sent (same version)
  std::int64_t supervisor_reselects = 0;  ///< a hand-over's selection sent again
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
  void on_stall(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void reassert_supervisor_law();
  void publish_objective(bool resend);
  /// Makes `objective` the one in force (a new version), publishes it, selects the gradient law
  /// (through the supervisor if on).
  void execute_objective(Objective objective);
  /// Returns the controller_select_t request_id sent.
  std::int64_t select(const std::string& law, const controller::ParameterValues& gains);
  /// Selects `law` unless the controller's status says it is active; before the first status,
  /// keeps it pending until one arrives. Returns the request_id sent now, or 0.
  std::int64_t ensure_law(const std::string& law, const controller::ParameterValues& gains);
  /// Publishes `knots` as version trajectory_version_ + 1 of trajectory 1; returns the version.
  int publish_trajectory(std::vector<TrajectoryKnot> knots, std::int64_t plan_request_id,
                         std::int64_t start_utime);
  /// Publishes a supervisor decision, with the law selection it implies (if any).
  void supervise(const SupervisorDecision& d, std::int64_t stall_sender, std::int64_t stall_seq,
                 double planning_time);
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
  std::unique_ptr<Supervisor> supervisor_;
  std::vector<lcm::Subscription*> subscriptions_;
  std::string ch_request_, ch_status_in_, ch_state_, ch_plan_status_, ch_objective_, ch_select_,
      ch_refusal_, ch_stall_, ch_supervisor_, ch_reference_;
  PlannerNodeCounters counters_;
  std::int64_t session_ = 0;
  std::int64_t state_utime_ = 0;
  std::int64_t state_seq_ = -1;
  std::size_t next_task_ = 0;  // options_.tasks[next_task_] is the next to run
  std::int64_t last_stall_sender_ = 0, last_stall_seq_ = -1;  // the newest stall handled
  std::int64_t last_supervisor_utime_ = 0;  // state time the last decision went out
  std::int64_t last_trajectory_utime_ = 0;  // state time the trajectory last went out
  std::int64_t last_select_utime_ = 0;      // state time of the last selection sent
  Eigen::VectorXd q_now_;
  std::string active_law_;   // from the controller's newest status; "" before the first
  std::string pending_law_;  // to select once a status arrives ("" = none)
  controller::ParameterValues pending_gains_;
  std::optional<Objective> objective_;  // in force (what ARM_OBJECTIVE carries)
  std::int64_t objective_id_ = 0;       // the planner's one objective id (versions count up)
  std::vector<TrajectoryKnot> knots_;   // the trajectory in force (as published)
  // Its start (state clock): the controller's resolved start from its status, else (until a
  // status shows it) the state time at publication.
  std::int64_t trajectory_start_utime_ = 0;
  std::int64_t active_trajectory_id_ = 0;  // the controller's, from its status
  std::int64_t active_trajectory_sender_ = 0;
  std::int64_t last_resend_utime_ = 0;
  std::int64_t plan_status_seq_ = -1, objective_seq_ = -1, select_seq_ = -1, refusal_seq_ = -1,
               supervisor_seq_ = -1;
  std::int64_t select_request_id_ = 0;
  bool trajectory_confirmed_ = false;     // a status showed the controller on trajectory_version_
  int reselects_left_ = 0;                // repetitions the current hand-over may still make
  bool tracking_select_pending_ = false;  // select the tracking law once the trajectory shows
  bool lockstep_ = false;
  // While a request is handled, a new trajectory is staged, not published: the PLAN_STATUS
  // answer goes first (a small datagram sent after a multi-megabyte trajectory was lost at
  // receivers still reading the burst), and the trajectory when the handler ends.
  bool stage_trajectory_ = false;
  bool trajectory_staged_ = false;
  void publish_staged_trajectory();
  int trajectory_version_ = -1;  // of its one trajectory id (1)
  int objective_version_ = -1;
  std::atomic<bool> stop_{false};
};

}  // namespace arm::planner
