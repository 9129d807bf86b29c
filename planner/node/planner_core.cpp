// Kept whole: its handlers share the plan in force, the supervisor and the publication order.
// PlannerCore: requests answered and executed, states and statuses followed, the supervisor's
// decisions carried out, every output handed to the PlannerPublisher in publication order.
#include "planner_core.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <variant>

#include "arm/messages/node_support.hpp"
#include "arm/messages/refusal_fill.hpp"
#include "arm/planner/motion_planner.hpp"
#include "arm/planner/objective_wire.hpp"
#include "arm/planner/planner_registry.hpp"
#include "arm/planner/request_objective.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/reference_knot_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "arm_msgs/supervisor_event_t.hpp"
#include "arm_msgs/task_objective_t.hpp"

namespace arm::planner {

namespace {

using arm_msgs::plan_status_t;
using arm_msgs::planner_request_t;
using arm_msgs::refusal_t;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kRefusalsLogged = 5;

}  // namespace

struct PlannerCore::Wire {
  plan_status_t status;
  arm_msgs::task_objective_t objective;
  arm_msgs::controller_select_t select{};
  arm_msgs::reference_trajectory_t trajectory;
  refusal_t refusal;
  arm_msgs::supervisor_event_t supervisor;
};

PlannerChannels::PlannerChannels(const std::string& p)
    : request(p + "/PLANNER_REQUEST"),
      status_in(p + "/CONTROLLER_STATUS"),
      state(p + "/ARM_STATE"),
      plan_status(p + "/PLAN_STATUS"),
      objective(p + "/ARM_OBJECTIVE"),
      select(p + "/CONTROLLER_SELECT"),
      refusal(p + "/REFUSAL"),
      stall(p + "/ARM_STALL"),
      supervisor(p + "/SUPERVISOR"),
      reference(p + "/ARM_REFERENCE") {}

PlannerCore::PlannerCore(const model::RobotDescription& robot, const PlannerNodeOptions& options,
                         PlannerPublisher& publisher, PlannerClocks clocks)
    : options_(options),
      robot_(robot),
      publisher_(publisher),
      clocks_(std::move(clocks)),
      wire_(std::make_unique<Wire>()) {
  if (!clocks_.steady) clocks_.steady = [] { return messages::steady_seconds(); };
  if (!clocks_.utime) {
    clocks_.utime = [] {
      return std::chrono::duration_cast<std::chrono::microseconds>(
                 std::chrono::system_clock::now().time_since_epoch())
          .count();
    };
  }
  options_.validate();  // naming the scenario's keys (arm-planner checks its flags itself)
  if (options_.prefix.empty()) options_.prefix = robot_.model.name;
  if (!messages::valid_channel_prefix(options_.prefix)) {
    throw std::invalid_argument(fmt::format(
        "channel prefix '{}' may hold only letters, digits, '_', '-' and inner '/'; pass --prefix",
        options_.prefix));
  }
  MotionPlannerOptions motion;
  motion.knot_interval = options_.knot_interval;
  if (options_.acceleration_limit > 0.0) {
    motion.acceleration_limits =
        Eigen::VectorXd::Constant(robot_.model.dof(), options_.acceleration_limit);
  }
  motion_ = std::make_unique<MotionPlanner>(robot_.model, motion);
  session_ = options_.sender_id > 0 ? options_.sender_id : messages::random_session_id();
  objective_id_ = 1;
  channels_ = PlannerChannels(options_.prefix);
  if (options_.supervisor.enabled) {
    supervisor_ = std::make_unique<Supervisor>(robot_.model, options_.supervisor);
  }
}

PlannerCore::~PlannerCore() = default;

std::int64_t PlannerCore::stamp() const {
  if (lockstep_) return state_utime_;
  return clocks_.utime();
}

void PlannerCore::refuse(const std::string& channel, const char* type, std::int64_t sender,
                         std::int64_t seq, int reason, const std::string& field,
                         const std::string& text) {
  ++counters_.inputs_refused;
  messages::fill_refusal(wire_->refusal, stamp(), session_, ++refusal_seq_, options_.node_name,
                         counters_.inputs_refused,
                         {channel, type, sender, seq, reason, field, text},
                         options_.log ? kRefusalsLogged : 0);
  publisher_.refusal(wire_->refusal);
}

void PlannerCore::state(const arm_msgs::arm_state_t& msg) {
  // Only the start configuration and the clock are needed; a state of another robot is the
  // controller's to refuse, so it is skipped here without a refusal.
  const arm_msgs::arm_state_t* s = &msg;
  if (s->num_joints != robot_.model.dof()) return;
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(s->q.data(), s->num_joints);
  if (!q.allFinite()) return;
  q_now_ = std::move(q);
  state_utime_ = s->utime;
  state_seq_ = s->seq;
  const double sim_t = static_cast<double>(s->sim_utime) * 1e-6;
  while (next_task_ < options_.tasks.size() && options_.tasks[next_task_].at <= sim_t + 1e-9) {
    const ScheduledTask& task = options_.tasks[next_task_++];
    if (options_.log) {
      fmt::print(stderr, "{}: t = {:.3f} s: task of {}\n", options_.node_name, sim_t, task.origin);
    }
    execute_objective(task.objective);
  }
  lockstep_ = (s->arm_flags & arm_msgs::arm_state_t::ARM_FLAG_LOCKSTEP) != 0;
  if (objective_ && options_.resend_period > 0.0 &&
      static_cast<double>(state_utime_ - last_resend_utime_) * 1e-6 >= options_.resend_period) {
    publish_objective(true);
  }
  // The last decision again (same seq), like the objective: a logger or viewer that lost the
  // datagram still gets it.
  if (supervisor_ && supervisor_seq_ >= 0 && options_.resend_period > 0.0 &&
      static_cast<double>(state_utime_ - last_supervisor_utime_) * 1e-6 >= options_.resend_period) {
    publisher_.supervisor(wire_->supervisor);
    last_supervisor_utime_ = state_utime_;
    ++counters_.supervisor_resends;
  }
  // The trajectory in force again (same version: a controller that holds it ignores it).
  if (!knots_.empty() && options_.resend_period > 0.0 &&
      static_cast<double>(state_utime_ - last_trajectory_utime_) * 1e-6 >= options_.resend_period) {
    publisher_.trajectory(wire_->trajectory);
    last_trajectory_utime_ = state_utime_;
    ++counters_.trajectory_resends;
  }
  if (supervisor_ && supervisor_->mode() == SupervisorMode::kTracking && !knots_.empty()) {
    // Time along the trajectory counts only once the controller's status shows it follows it
    // (a lost datagram or a refused selection must not end the tracking phase by the clock).
    const double time_left =
        trajectory_confirmed_
            ? knots_.back().t - static_cast<double>(state_utime_ - trajectory_start_utime_) * 1e-6
            : std::numeric_limits<double>::infinity();
    if (auto d = supervisor_->on_state(q_now_, time_left)) {
      knots_.clear();  // the task-encoding path again: nothing to splice into
      supervise(*d, 0, -1, kNaN);
    }
  }
}

void PlannerCore::status(const arm_msgs::controller_status_t& msg) {
  const arm_msgs::controller_status_t* s = &msg;
  active_law_ = s->active_law;
  if (!pending_law_.empty()) ensure_law(std::string(pending_law_), pending_gains_);
  active_trajectory_id_ = s->active_trajectory_id;
  active_trajectory_sender_ = s->sender_id;
  // The controller resolves a start_utime of 0 at the first state after receipt; its status
  // says when, which is what splicing and the supervisor's end-of-trajectory test measure from.
  if (s->active_trajectory_id == 1 && s->active_trajectory_version == trajectory_version_ &&
      s->active_trajectory_start_utime != 0 && !knots_.empty()) {
    trajectory_start_utime_ = s->active_trajectory_start_utime;
    trajectory_confirmed_ = true;
  }
  reassert_supervisor_law();
}

void PlannerCore::reassert_supervisor_law() {
  // Called on each controller status. To tracking: the law is selected only once the status
  // shows the controller holds the supervisor's trajectory (which rests at its start for
  // tracking_hold after receipt, so computed torque's first torque holds the arm where it is:
  // selected without the trajectory, it would pull towards the old set point and the
  // LawSwitch would refuse the jump). A trajectory or a selection that does not show in the
  // status within reselect_period of state time is sent again (the trajectory as its next
  // version, resting anew), at most `reselects` times per hand-over (SupervisorOptions).
  if (!supervisor_ || supervisor_->mode() == SupervisorMode::kIdle || active_law_.empty()) return;
  const bool tracking = supervisor_->mode() == SupervisorMode::kTracking;
  const std::string& want = tracking ? options_.tracking_law : options_.gradient_law;
  const auto& gains = tracking ? options_.tracking_gains : options_.gradient_gains;
  const auto since = [&](std::int64_t utime) {
    return static_cast<double>(state_utime_ - utime) * 1e-6;
  };
  if (tracking && !trajectory_confirmed_) {
    if (!knots_.empty() && reselects_left_ > 0 &&
        since(last_trajectory_utime_) >= options_.supervisor.reselect_period) {
      publish_trajectory(knots_, 0, 0);
      --reselects_left_;
      ++counters_.supervisor_reselects;
      tracking_select_pending_ = true;
    }
    return;
  }
  if (active_law_ == want) {
    tracking_select_pending_ = false;
    return;
  }
  if (tracking && tracking_select_pending_) {
    tracking_select_pending_ = false;
    const std::int64_t id = select(want, gains);
    if (options_.log) {
      fmt::print(stderr,
                 "{}: supervisor: the controller holds trajectory 1 v{}: selects {} "
                 "(request {})\n",
                 options_.node_name, trajectory_version_, want, id);
    }
    return;
  }
  if (reselects_left_ <= 0 || since(last_select_utime_) < options_.supervisor.reselect_period)
    return;
  --reselects_left_;
  ++counters_.supervisor_reselects;
  if (tracking && !knots_.empty()) {  // again from rest, then the law once it shows
    publish_trajectory(knots_, 0, 0);
    tracking_select_pending_ = true;
  } else {
    select(want, gains);
  }
  if (options_.log) {
    fmt::print(stderr, "{}: supervisor: the controller runs {}, not {}: the hand-over again\n",
               options_.node_name, active_law_, want);
  }
}

void PlannerCore::publish_objective(bool resend) {
  auto& m = wire_->objective;
  m.utime = stamp();
  m.sender_id = session_;
  m.seq = ++objective_seq_;
  objective_->id = objective_id_;
  objective_->version = objective_version_;
  // The message names the tool point by a frame and an offset in it (frame_point inverts
  // tool_point exactly).
  const task::FramePoint tool = task::frame_point(robot_.model, objective_->tool);
  wire::objective_to_message(*objective_, tool.frame, tool.offset, m);
  publisher_.objective(m);
  last_resend_utime_ = state_utime_;
  if (resend) {
    ++counters_.objective_resends;
  } else {
    ++counters_.objectives_published;
  }
}

void PlannerCore::request_undecodable(const std::string& why) {
  refuse(channels_.request, "planner_request_t", 0, -1, refusal_t::REASON_DECODE_FAILED, "", why);
}

void PlannerCore::request(const planner_request_t& msg) {
  const planner_request_t* m = &msg;
  const double t0 = clocks_.steady();
  // Every path below ends with answer(); a trajectory the request made goes out after it.
  stage_trajectory_ = true;
  struct PublishStagedAtEnd {
    PlannerCore& node;
    explicit PublishStagedAtEnd(PlannerCore& n) : node(n) {}
    PublishStagedAtEnd(const PublishStagedAtEnd&) = delete;
    PublishStagedAtEnd& operator=(const PublishStagedAtEnd&) = delete;
    ~PublishStagedAtEnd() {
      node.stage_trajectory_ = false;
      node.publish_staged_trajectory();
    }
  } publish_staged_at_end(*this);
  plan_status_t& st = wire_->status;
  st.request_id = m->request_id;
  st.request_sender_id = m->sender_id;
  st.method = m->method;
  st.reason.clear();
  st.time_spent = 0.0;
  st.path_length = kNaN;
  st.trajectory_duration = kNaN;
  st.num_waypoints = 0;
  st.executed = false;
  st.trajectory_id = 0;
  st.trajectory_version = -1;
  st.objective_id = 0;
  st.objective_version = -1;
  st.result = plan_status_t::RESULT_INVALID_REQUEST;
  auto answer = [&] {
    st.utime = stamp();
    st.sender_id = session_;
    st.seq = ++plan_status_seq_;
    st.time_spent = clocks_.steady() - t0;
    publisher_.plan_status(st);
    ++counters_.requests;
    if (st.result != plan_status_t::RESULT_SUCCESS) ++counters_.requests_refused;
    if (options_.log) {
      fmt::print(stderr, "{}: request {} ({}): {}{}\n", options_.node_name, m->request_id,
                 m->method, st.result == plan_status_t::RESULT_SUCCESS ? "success" : "failed",
                 st.reason.empty() ? "" : ": " + st.reason);
    }
  };
  if (m->sender_id <= 0 || m->request_id <= 0) {
    st.reason = "sender_id and request_id must be > 0";
    answer();
    return;
  }
  if (!is_objective_method(m->method) && find_planner(m->method) == nullptr) {
    st.reason = fmt::format("unknown method '{}'; methods: objective, navigation, {}", m->method,
                            known_planner_list());
    answer();
    return;
  }
  if (m->num_start_joints != 0 && m->num_start_joints != robot_.model.dof()) {
    st.reason = fmt::format("num_start_joints is {}: 0 (start from the newest state) or {}",
                            m->num_start_joints, robot_.model.dof());
    answer();
    return;
  }
  Eigen::VectorXd start = q_now_;
  if (m->num_start_joints > 0)
    start = Eigen::Map<const Eigen::VectorXd>(m->q_start.data(), m->num_start_joints);
  if (!is_objective_method(m->method)) {
    plan_motion(*m, start, st);
    answer();
    return;
  }
  RequestObjective built = objective_for_request(*m, robot_.model, start);
  if (!built.objective) {
    st.reason = fmt::format("{}: {}", built.error.field, built.error.text);
    if (built.error.field == "obstacles" &&
        built.error.reason_code == refusal_t::REASON_INCONSISTENT) {
      st.result = plan_status_t::RESULT_START_IN_COLLISION;
    }
    answer();
    return;
  }
  st.result = plan_status_t::RESULT_SUCCESS;
  st.reason = built.note;
  if (m->execute) {
    execute_objective(std::move(*built.objective));
    st.executed = true;
    st.objective_id = objective_id_;
    st.objective_version = objective_version_;
  }
  answer();
}

void PlannerCore::execute_objective(task::Objective objective) {
  objective_ = std::move(objective);
  knots_.clear();  // the task-encoding path now: no trajectory to splice into
  ++objective_version_;
  publish_objective(false);  // sets the id and version in objective_
  if (supervisor_) {
    supervise(supervisor_->on_task(*objective_, q_now_), 0, -1, kNaN);
  } else {
    ensure_law(options_.gradient_law, options_.gradient_gains);
  }
}

std::int64_t PlannerCore::ensure_law(const std::string& law,
                                     const controller::ParameterValues& gains) {
  if (active_law_.empty()) {  // no status yet: select once one says which law runs
    pending_law_ = law;
    pending_gains_ = gains;
    return 0;
  }
  pending_law_.clear();
  return active_law_ != law ? select(law, gains) : 0;
}

std::int64_t PlannerCore::select(const std::string& law, const controller::ParameterValues& gains) {
  auto& sel = wire_->select;
  sel.utime = stamp();
  sel.sender_id = session_;
  sel.seq = ++select_seq_;
  sel.request_id = ++select_request_id_;
  sel.action = arm_msgs::controller_select_t::ACTION_SELECT;
  sel.law_name = law;
  sel.param_names.clear();
  sel.param_values.clear();
  for (const auto& [name, values] : gains) {
    for (double v : values) {
      sel.param_names.push_back(name);
      sel.param_values.push_back(v);
    }
  }
  sel.num_params = static_cast<std::int32_t>(sel.param_names.size());
  sel.extra_config = "";
  sel.apply_at_utime = 0;
  if (options_.auth_key) {
    messages::sign(sel, *options_.auth_key, channels_.select);
  } else {
    sel.mac_length = 0;
    sel.mac.clear();
  }
  publisher_.select(sel);
  last_select_utime_ = state_utime_;
  ++counters_.selects_sent;
  return sel.request_id;
}

void PlannerCore::plan_motion(const planner_request_t& m, const Eigen::VectorXd& start,
                              plan_status_t& st) {
  const int n = robot_.model.dof();
  if (start.size() != n) {
    st.result = plan_status_t::RESULT_INVALID_REQUEST;
    st.reason = "no state to start from yet (give q_start, or wait for ARM_STATE)";
    return;
  }
  // A trajectory of ours is in force and moving: splice the new plan in at the first knot at
  // rest (every waypoint is one) at least trajectory_lead ahead of the present, so the reference
  // stays continuous in q and q'. Without one, plan from `start`.
  const double now = static_cast<double>(state_utime_ - trajectory_start_utime_) * 1e-6;
  std::size_t splice = knots_.size();  // knots_.size(): no splice
  if (m.num_start_joints == 0 && !knots_.empty() && active_trajectory_id_ == 1 &&
      now < knots_.back().t) {
    for (std::size_t k = 0; k < knots_.size(); ++k) {
      if (knots_[k].t >= now + options_.trajectory_lead && knots_[k].qd.isZero(1e-12)) {
        splice = k;
        break;
      }
    }
    if (splice == knots_.size()) splice = knots_.size() - 1;  // the end, at rest
  }
  const bool spliced = splice < knots_.size();
  PlanRequest r;
  r.planner = m.method;
  r.q_start = spliced ? knots_[splice].q : start;
  r.goal_kind = static_cast<task::GoalKind>(m.goal_kind);
  r.q_goal = Eigen::Map<const Eigen::VectorXd>(m.q_goal.data(), m.num_joints);
  r.goal_position = Eigen::Vector3d(m.goal_position[0], m.goal_position[1], m.goal_position[2]);
  r.goal_orientation = Eigen::Quaterniond(m.goal_quaternion[0], m.goal_quaternion[1],
                                          m.goal_quaternion[2], m.goal_quaternion[3]);
  r.tool_link = m.tool_link;
  r.tool_point = Eigen::Vector3d(m.tool_point[0], m.tool_point[1], m.tool_point[2]);
  if (auto bad = wire::obstacles_from_messages(m.obstacles, m.num_obstacles, r.obstacles)) {
    st.result = plan_status_t::RESULT_INVALID_REQUEST;
    st.reason = fmt::format("{}: {}", bad->field, bad->text);
    return;
  }
  for (int i = 0; i < m.num_params; ++i) {
    r.params.emplace_back(m.param_names[static_cast<std::size_t>(i)],
                          m.param_values[static_cast<std::size_t>(i)]);
  }
  r.time_limit = m.time_limit;
  // A seed from the request, so that the same request plans the same path (OMPL's generator
  // is process-wide; this node plans one request at a time).
  r.seed = static_cast<std::uint32_t>(m.request_id % 4294967291LL) + 1U;
  const PlanOutcome out = motion_->plan(r);
  st.result = static_cast<std::int32_t>(out.result);
  st.reason = out.reason;
  st.path_length = out.path_length;
  st.trajectory_duration = out.trajectory_duration;
  st.num_waypoints = out.raw_waypoints;
  if (out.result != PlanResult::kSuccess || !m.execute) return;
  std::vector<TrajectoryKnot> knots;
  double offset = 0.0;
  std::int64_t start_utime = 0;  // a fresh trajectory: "on receipt"
  if (spliced) {
    knots.assign(knots_.begin(), knots_.begin() + static_cast<long>(splice) + 1);
    offset = knots_[splice].t;
    start_utime = trajectory_start_utime_;  // explicit: the version revises, timing continues
    st.reason = fmt::format("spliced into trajectory 1 v{} at t = {:.3f} s (a knot at rest)",
                            trajectory_version_, offset);
  }
  if (spliced && !out.trajectory.empty()) knots.back().qdd = out.trajectory.front().qdd;
  for (std::size_t k = spliced ? 1 : 0; k < out.trajectory.size(); ++k) {
    TrajectoryKnot knot = out.trajectory[k];
    knot.t += offset;
    knots.push_back(std::move(knot));
  }
  st.executed = true;
  st.trajectory_id = 1;
  st.trajectory_version = publish_trajectory(std::move(knots), m.request_id, start_utime);
  objective_.reset();  // the servo path now: no objective re-sends
  if (supervisor_ && supervisor_->mode() != SupervisorMode::kIdle) {
    supervisor_->on_manual_override();
    if (options_.log) {
      fmt::print(stderr, "{}: supervisor: request {} ({}) takes over; supervisor idle\n",
                 options_.node_name, m.request_id, m.method);
    }
  }
  ensure_law(options_.tracking_law, options_.tracking_gains);
}

void PlannerCore::publish_staged_trajectory() {
  if (!trajectory_staged_) return;
  trajectory_staged_ = false;
  publisher_.trajectory(wire_->trajectory);
}

int PlannerCore::publish_trajectory(std::vector<TrajectoryKnot> knots, std::int64_t plan_request_id,
                                    std::int64_t start_utime) {
  publish_staged_trajectory();  // a second one in the same handler: the first goes out, in order
  const int n = robot_.model.dof();
  if (start_utime == 0) {
    trajectory_start_utime_ = state_utime_;  // until a status says
    trajectory_confirmed_ = false;
  }
  knots_ = std::move(knots);
  auto& t = wire_->trajectory;
  t.utime = stamp();
  t.sender_id = session_;
  t.seq = counters_.trajectories_published++;
  t.trajectory_id = 1;
  t.version = ++trajectory_version_;
  t.plan_request_id = plan_request_id;
  t.start_utime = start_utime;
  t.interpolation = arm_msgs::reference_trajectory_t::INTERP_CUBIC;
  // The exact bound for the planner's knots (quadratic within each span; time_parameterization):
  // the controller would otherwise derive it by sampling every span.
  t.qd_norm_bound = velocity_norm_bound(knots_);
  t.num_joints = n;
  t.joint_names.clear();
  for (const auto& b : robot_.model.bodies) t.joint_names.push_back(b.joint.name);
  t.knots.clear();
  for (const auto& k : knots_) {
    arm_msgs::reference_knot_t knot;
    knot.t = k.t;
    knot.num_joints = n;
    knot.q.assign(k.q.data(), k.q.data() + n);
    knot.qd.assign(k.qd.data(), k.qd.data() + n);
    knot.qdd.assign(k.qdd.data(), k.qdd.data() + n);
    t.knots.push_back(std::move(knot));
  }
  t.num_knots = static_cast<std::int32_t>(t.knots.size());
  if (stage_trajectory_) {
    trajectory_staged_ = true;  // on_request publishes it after its answer
  } else {
    publisher_.trajectory(t);
  }
  last_trajectory_utime_ = state_utime_;
  return t.version;
}

void PlannerCore::stall_undecodable(const std::string& why) {
  refuse(channels_.stall, "stall_event_t", 0, -1, refusal_t::REASON_DECODE_FAILED, "", why);
}

void PlannerCore::stall(const arm_msgs::stall_event_t& msg) {
  const arm_msgs::stall_event_t* m = &msg;
  if (!supervisor_) return;  // without a supervisor the node does not subscribe to stalls
  if (m->num_joints != robot_.model.dof()) {
    refuse(channels_.stall, "stall_event_t", m->sender_id, m->seq, refusal_t::REASON_SIZE_MISMATCH,
           "num_joints",
           fmt::format("{} joints; robot {} has {}", m->num_joints, robot_.model.name,
                       robot_.model.dof()));
    return;
  }
  if (m->sender_id == last_stall_sender_ && m->seq == last_stall_seq_) {
    ++counters_.stall_resends;  // the controller re-sends a stall while it lasts
    return;
  }
  last_stall_sender_ = m->sender_id;
  last_stall_seq_ = m->seq;
  ++counters_.stalls_received;
  StallReport report;
  report.objective_id = m->objective_id;
  report.objective_version = m->objective_version;
  report.q = Eigen::Map<const Eigen::VectorXd>(m->q.data(), m->num_joints);
  report.reason = m->reason;
  auto asked = supervisor_->on_stall(report);
  if (auto* d = std::get_if<SupervisorDecision>(&asked)) {
    supervise(*d, m->sender_id, m->seq, kNaN);
    return;
  }
  const PlanRequest& r = std::get<PlanRequest>(asked);
  ++counters_.supervisor_plans;
  const double t0 = clocks_.steady();
  const PlanOutcome out = motion_->plan(r);
  const double planning_time = clocks_.steady() - t0;
  const SupervisorDecision d = supervisor_->on_plan(out, report.q);
  if (d.event == SupervisorEvent::kStallPlanned) {
    // The trajectory rests at its start for tracking_hold after receipt: the tracking law is
    // selected once a status shows the controller holds it, while the reference still rests
    // where the arm does (reassert_supervisor_law).
    publish_trajectory(rest_then_follow(out.trajectory, options_.supervisor.tracking_hold), 0, 0);
  }
  supervise(d, m->sender_id, m->seq, planning_time);
}

void PlannerCore::supervise(const SupervisorDecision& d, std::int64_t stall_sender,
                            std::int64_t stall_seq, double planning_time) {
  std::int64_t select_id = 0;
  std::string law;
  if (d.hands_over()) {
    reselects_left_ = options_.supervisor.reselects;
    const bool tracking = d.to == SupervisorMode::kTracking;
    law = tracking ? options_.tracking_law : options_.gradient_law;
    // A hand-over is a hot-swap with the configuration's gains (none if the law is active).
    // To tracking: at the status that shows the trajectory held (reassert_supervisor_law).
    tracking_select_pending_ = tracking;
    if (!tracking) select_id = ensure_law(law, options_.gradient_gains);
  }
  auto& e = wire_->supervisor;
  e.utime = stamp();
  e.sender_id = session_;
  e.seq = ++supervisor_seq_;
  e.event = static_cast<std::int32_t>(d.event);
  e.from_mode = static_cast<std::int32_t>(d.from);
  e.to_mode = static_cast<std::int32_t>(d.to);
  e.reason = d.reason;
  e.law_name = law;
  e.select_request_id = select_id;
  const auto& objective = supervisor_->objective();
  e.objective_id = objective ? objective->id : 0;
  e.objective_version = objective ? objective->version : -1;
  const bool tracking = d.to == SupervisorMode::kTracking;
  e.trajectory_id = tracking ? 1 : 0;
  e.trajectory_version = tracking ? trajectory_version_ : -1;
  e.stall_sender_id = stall_sender;
  e.stall_seq = stall_seq;
  e.state_seq = state_seq_;
  e.goal_error = d.goal_error;
  e.planning_time = planning_time;
  publisher_.supervisor(e);
  last_supervisor_utime_ = state_utime_;
  ++counters_.supervisor_events;
  if (options_.log) {
    const std::string what =
        law.empty()      ? std::string()
        : select_id != 0 ? fmt::format(", selects {} (request {})", law, select_id)
                         : fmt::format(", {} (active, or selected at the first status)", law);
    fmt::print(stderr, "{}: supervisor: {} ({} -> {}){}: {}\n", options_.node_name,
               to_string(d.event), to_string(d.from), to_string(d.to), what, d.reason);
  }
}

}  // namespace arm::planner
