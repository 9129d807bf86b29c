// The arm-planner's core: what the node does with each message it receives, without the bus. It
// answers a planner request with a plan_status_t and, for an executed request, the result for
// the controller: a task objective (methods "objective" and "navigation", planner/io) and the
// selection of the gradient law, or an OMPL plan (method = a planner name, planner/motion) as a
// reference trajectory and the selection of the tracking law, each selection only if another
// law is active. It follows states (the start, the clock, the scenario's timed tasks) and
// controller statuses (the active law), and re-sends the objective, the trajectory and the
// supervisor's last decision every `resend_period` of state time. With a supervisor
// (options.supervisor.enabled, supervisor.hpp) it also takes stall events: a stall of its
// objective is planned around with OMPL and tracked, and the arm is handed back to the gradient
// law near the goal. Bad input is refused. Its outputs go, in publication order, to a
// PlannerPublisher: the node's publishes them, a test's keeps them.
//
// Inputs are decoded messages (the node checks the counts and decodes, and tells the core what
// did not decode). A plan runs in the call that asks for it. Not thread-safe: one thread calls
// every method.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/control_law.hpp"
#include "arm/messages/message_auth.hpp"
#include "arm/model/loaders.hpp"
#include "arm/planner/time_parameterization.hpp"
#include "arm/task/objective.hpp"
#include "planner_config.hpp"
#include "supervisor.hpp"

namespace arm_msgs {
class arm_state_t;
class controller_select_t;
class controller_status_t;
class planner_request_t;
class plan_status_t;
class reference_trajectory_t;
class refusal_t;
class stall_event_t;
class supervisor_event_t;
class task_objective_t;
}  // namespace arm_msgs

namespace arm::planner {

class MotionPlanner;

/// A task of a scenario's script: at `at` seconds of sim time (arm_state_t.sim_utime), the
/// planner publishes `objective` and selects the gradient law, as for a request of method
/// "objective" (and its supervisor, if on, watches it).
struct ScheduledTask {
  double at = 0.0;  ///< [s]
  task::Objective objective;
  std::string origin;  ///< "file.yaml: events[0]", for the log
};

/// The planner's configuration (planner_config.hpp: the scenario's `planner:` section, the
/// flags) and what the node is told at start besides.
struct PlannerNodeOptions : PlannerConfig {
  std::string prefix;  ///< channel prefix; "" = the robot's name (the scenario's `prefix`)
  std::vector<ScheduledTask> tasks;  ///< the scenario's task events, in time order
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

/// Where the core's outputs go, one call per message, in the order they are to be published.
class PlannerPublisher {
 public:
  virtual ~PlannerPublisher() = default;
  virtual void plan_status(const arm_msgs::plan_status_t& m) = 0;
  virtual void objective(const arm_msgs::task_objective_t& m) = 0;
  virtual void select(const arm_msgs::controller_select_t& m) = 0;
  virtual void trajectory(const arm_msgs::reference_trajectory_t& m) = 0;
  virtual void refusal(const arm_msgs::refusal_t& m) = 0;
  virtual void supervisor(const arm_msgs::supervisor_event_t& m) = 0;
};

/// The clocks the core reads; an empty one is the process's (steady clock, system clock).
struct PlannerClocks {
  std::function<double()> steady;       ///< [s] monotonic (time spent planning)
  std::function<std::int64_t()> utime;  ///< [us] since 1970 (realtime stamps)
};

/// The channels of a prefix (the node subscribes and publishes on them; the core names them in
/// refusals and signs selections for `select`).
struct PlannerChannels {
  PlannerChannels() = default;
  explicit PlannerChannels(const std::string& prefix);
  std::string request, status_in, state, plan_status, objective, select, refusal, stall, supervisor,
      reference;
};

class PlannerCore {
 public:
  /// Throws std::invalid_argument for bad options (the message says which).
  PlannerCore(const model::RobotDescription& robot, const PlannerNodeOptions& options,
              PlannerPublisher& publisher, PlannerClocks clocks = {});
  ~PlannerCore();
  PlannerCore(const PlannerCore&) = delete;
  PlannerCore& operator=(const PlannerCore&) = delete;

  /// A decoded request: answered with a plan_status_t (and executed if asked).
  void request(const arm_msgs::planner_request_t& m);
  /// A request that did not decode (`why`): refused.
  void request_undecodable(const std::string& why);
  /// A decoded state: the start and clock; runs the tasks due and the re-sends.
  void state(const arm_msgs::arm_state_t& s);
  /// A decoded controller status: the active law, the trajectory the controller holds.
  void status(const arm_msgs::controller_status_t& s);
  /// A decoded stall event (supervisor on; ignored without one).
  void stall(const arm_msgs::stall_event_t& m);
  /// A stall event that did not decode (`why`): refused.
  void stall_undecodable(const std::string& why);

  [[nodiscard]] const PlannerNodeCounters& counters() const { return counters_; }
  [[nodiscard]] const PlannerChannels& channels() const { return channels_; }
  [[nodiscard]] const PlannerNodeOptions& options() const { return options_; }
  [[nodiscard]] const model::RobotDescription& robot() const { return robot_; }
  [[nodiscard]] std::int64_t session() const { return session_; }
  [[nodiscard]] bool supervised() const { return supervisor_ != nullptr; }

 private:
  struct Wire;
  void reassert_supervisor_law();
  void publish_objective(bool resend);
  /// Makes `objective` the one in force (a new version), publishes it, selects the gradient law
  /// (through the supervisor if on).
  void execute_objective(task::Objective objective);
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

  PlannerNodeOptions options_;
  model::RobotDescription robot_;
  PlannerPublisher& publisher_;
  PlannerClocks clocks_;
  PlannerChannels channels_;
  std::unique_ptr<Wire> wire_;
  std::unique_ptr<MotionPlanner> motion_;
  std::unique_ptr<Supervisor> supervisor_;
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
  std::optional<task::Objective> objective_;  // in force (what ARM_OBJECTIVE carries)
  std::int64_t objective_id_ = 0;             // the planner's one objective id (versions count up)
  std::vector<TrajectoryKnot> knots_;         // the trajectory in force (as published)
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
};

}  // namespace arm::planner
