// PlantCore: construction, the outputs (states, re-sends, payloads, refusals) and stepping in
// both clocks. Its inputs are in plant_core_inputs.cpp.
#include "plant_core.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "arm/messages/node_support.hpp"
#include "arm/plant/fallback.hpp"
#include "arm/task/objective.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "state_fill.hpp"

namespace arm::plant {

// The gate mirrors the message codes as plain numbers; keep them equal.
static_assert(static_cast<int>(Reason::kDecodeFailed) == arm_msgs::refusal_t::REASON_DECODE_FAILED);
static_assert(static_cast<int>(Reason::kSizeMismatch) == arm_msgs::refusal_t::REASON_SIZE_MISMATCH);
static_assert(static_cast<int>(Reason::kNotFinite) == arm_msgs::refusal_t::REASON_NOT_FINITE);
static_assert(static_cast<int>(Reason::kOutOfRange) == arm_msgs::refusal_t::REASON_OUT_OF_RANGE);
static_assert(static_cast<int>(Reason::kUnknownCode) == arm_msgs::refusal_t::REASON_UNKNOWN_CODE);
static_assert(static_cast<int>(Reason::kUnknownName) == arm_msgs::refusal_t::REASON_UNKNOWN_NAME);
static_assert(static_cast<int>(Reason::kStale) == arm_msgs::refusal_t::REASON_STALE);
static_assert(static_cast<int>(Reason::kForeignSession) ==
              arm_msgs::refusal_t::REASON_FOREIGN_SESSION);
static_assert(static_cast<int>(Reason::kInconsistent) == arm_msgs::refusal_t::REASON_INCONSISTENT);
static_assert(static_cast<int>(Reason::kNotAllowed) == arm_msgs::refusal_t::REASON_NOT_ALLOWED);
static_assert(static_cast<int>(Reason::kUnauthenticated) ==
              arm_msgs::refusal_t::REASON_UNAUTHENTICATED);
static_assert(kModeTorque == arm_msgs::arm_command_t::MODE_TORQUE);
static_assert(kModeVoltage == arm_msgs::arm_command_t::MODE_VOLTAGE);
static_assert(static_cast<int>(InputMode::kTorque) == arm_msgs::arm_command_t::MODE_TORQUE);
static_assert(static_cast<int>(InputMode::kVoltage) == arm_msgs::arm_command_t::MODE_VOLTAGE);

namespace {

constexpr int kTripsLogged = 10;

CommandGateOptions gate_options(const model::RobotDescription& robot, const PlantOptions& plant,
                                const PlantCoreOptions& node) {
  if (!(node.watchdog_timeout > 0.0) || !std::isfinite(node.watchdog_timeout)) {
    throw std::invalid_argument(fmt::format(
        "--watchdog-timeout must be a positive number of seconds, got {}", node.watchdog_timeout));
  }
  if (!(node.max_command_age >= 0.0) || !std::isfinite(node.max_command_age)) {
    throw std::invalid_argument(
        fmt::format("--max-command-age must be a number of seconds >= 0 (0 = no limit), got {}",
                    node.max_command_age));
  }
  if (node.max_command_jump < 1) {
    throw std::invalid_argument(fmt::format(
        "--max-command-jump must be >= 1 (command seqs), got {}", node.max_command_jump));
  }
  CommandGateOptions g;
  g.dof = robot.model.dof();
  g.has_motors = plant.motors;
  g.watchdog_timeout = node.watchdog_timeout;
  g.clock = node.clock;
  g.max_command_age = node.clock == ClockMode::kRealtime ? node.max_command_age : 0.0;
  g.max_seq_jump = node.max_command_jump;
  return g;
}

}  // namespace

std::int64_t fixed_session_nonce(std::int64_t sender_id, const Plant& plant,
                                 const Eigen::VectorXd& q_initial) {
  const model::Model& m = plant.model();
  std::string text =
      fmt::format("arm-plant session nonce v1|{}|{}|{}|{:a}|{}|{}", sender_id, m.name, m.dof(),
                  plant.dt(), plant.substeps(), plant.options().motors ? 1 : 0);
  for (const auto& b : m.bodies) text += "|" + b.joint.name;
  for (Eigen::Index i = 0; i < q_initial.size(); ++i) text += fmt::format("|{:a}", q_initial[i]);
  return messages::digest_nonce(text);
}

std::string describe_non_finite(const Measurement& m, bool motors) {
  const std::pair<const char*, const Eigen::VectorXd*> fields[] = {
      {"q", &m.q},
      {"qd", &m.qd},
      {"tau_measured", &m.tau_measured},
      {"tau_applied", &m.tau_applied},
      {"motor_q", &m.motor_q},
      {"motor_qd", &m.motor_qd},
      {"voltage_applied", &m.voltage_applied},
      {"motor_current", &m.current}};
  for (std::size_t k = 0; k < std::size(fields); ++k) {
    if (k >= 4 && !motors) break;
    const Eigen::VectorXd& v = *fields[k].second;
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) return fmt::format("{}[{}] = {}", fields[k].first, i, v[i]);
    }
  }
  return "";
}

std::string payload_problem(const Plant& plant, double mass, const Eigen::Vector3d& com) {
  if (!std::isfinite(mass) || mass < 0.0 || mass > plant.max_payload_mass()) {
    return fmt::format("payload_mass {} kg is not in [0, {}] kg (10 times the arm's total mass)",
                       mass, plant.max_payload_mass());
  }
  if (!com.allFinite() || com.norm() > kMaxPayloadOffset) {
    return fmt::format(
        "payload_com ({}, {}, {}) m is not finite or farther than {} m from the last body's origin",
        com.x(), com.y(), com.z(), kMaxPayloadOffset);
  }
  return "";
}

std::vector<ContactObstacle> contact_obstacles(const task::Objective& objective) {
  std::vector<ContactObstacle> out;
  out.reserve(objective.obstacles.size());
  for (const task::Obstacle& o : objective.obstacles) {
    ContactObstacle c;
    c.id = o.id;
    c.name = o.name;
    c.shape.kind = o.shape == task::Obstacle::Shape::kBox        ? model::Shape::Kind::kBox
                   : o.shape == task::Obstacle::Shape::kCylinder ? model::Shape::Kind::kCylinder
                                                                 : model::Shape::Kind::kSphere;
    c.shape.size = o.dims;
    c.shape.origin = o.pose;
    const bool seen = std::any_of(out.begin(), out.end(), [&](const ContactObstacle& x) {
      return x.id == c.id && x.shape.kind == c.shape.kind && x.shape.size == c.shape.size &&
             x.shape.origin.matrix() == c.shape.origin.matrix();
    });
    if (!seen) out.push_back(std::move(c));
  }
  return out;
}

PlantCore::PlantCore(const model::RobotDescription& robot, const PlantOptions& plant_options,
                     const PlantCoreOptions& options, PlantCoreChannels channels,
                     PlantClocks clocks, PlantPublisher& publisher,
                     std::optional<std::int64_t> nonce)
    : options_(options),
      channels_(std::move(channels)),
      clocks_(std::move(clocks)),
      publisher_(publisher),
      plant_(robot, plant_options),
      data_(robot.model),
      gate_(gate_options(robot, plant_options, options)) {
  const int n = plant_.dof();
  const double dt = plant_.dt();
  if (!clocks_.steady || !clocks_.utime)
    throw std::invalid_argument("PlantCore needs both clocks (PlantClocks::steady and ::utime)");
  if (!(options_.resend_interval > 0.0) || !std::isfinite(options_.resend_interval)) {
    throw std::invalid_argument(
        fmt::format("--resend-interval must be a positive number of seconds, got {}",
                    options_.resend_interval));
  }
  if (!(options_.duration >= 0.0) || !std::isfinite(options_.duration)) {
    throw std::invalid_argument(
        fmt::format("--duration must be >= 0 s of sim time (0 = run until stopped), got {}",
                    options_.duration));
  }
  if (!(options_.publish_rate >= 0.0) || !std::isfinite(options_.publish_rate)) {
    throw std::invalid_argument(
        fmt::format("--rate must be >= 0 Hz, got {}", options_.publish_rate));
  }
  if (options_.publish_rate > 0.0) {
    const double per_step = 1.0 / (options_.publish_rate * dt);
    if (per_step < 1.0 - 1e-9) {
      throw std::invalid_argument(
          fmt::format("--rate {} Hz is above the step rate 1/dt = {} Hz; the plant publishes at "
                      "most once per step: lower "
                      "--rate or plant.dt",
                      options_.publish_rate, 1.0 / dt));
    }
    decimation_ = std::max(1, static_cast<int>(std::lround(per_step)));
  }
  if (!(options_.payload_resend_period > 0.0) || !std::isfinite(options_.payload_resend_period)) {
    throw std::invalid_argument(fmt::format("payload re-send period must be > 0 s, got {}",
                                            options_.payload_resend_period));
  }
  payloads_ = options_.payloads;
  for (const PayloadEvent& e : payloads_) {
    const std::string problem = payload_problem(plant_, e.mass, e.com);
    if (!std::isfinite(e.at) || e.at < 0.0 || !problem.empty()) {
      throw std::invalid_argument(fmt::format(
          "{}: payload event: {}", e.origin,
          problem.empty() ? fmt::format("time {} s is not a finite number >= 0", e.at) : problem));
    }
  }
  std::stable_sort(payloads_.begin(), payloads_.end(),
                   [](const PayloadEvent& a, const PayloadEvent& b) { return a.at < b.at; });
  obstacle_events_ = options_.obstacle_events;
  for (const ObstacleEvent& e : obstacle_events_) {
    if (!std::isfinite(e.at) || e.at < 0.0) {
      throw std::invalid_argument(
          fmt::format("{}: obstacles: time {} s is not a finite number >= 0", e.origin, e.at));
    }
    if (e.obstacles.size() > static_cast<std::size_t>(kMaxContactObstacles)) {
      throw std::invalid_argument(
          fmt::format("{}: {} obstacles; the plant's world holds at most {}", e.origin,
                      e.obstacles.size(), kMaxContactObstacles));
    }
  }
  std::stable_sort(obstacle_events_.begin(), obstacle_events_.end(),
                   [](const ObstacleEvent& a, const ObstacleEvent& b) { return a.at < b.at; });

  // Initial state.
  q_initial_.resize(n);
  if (options_.initial_q.empty()) {
    for (int i = 0; i < n; ++i) {
      const model::Joint& j = robot.model.bodies[i].joint;
      q_initial_[i] = std::clamp(0.0, j.lower, j.upper);
    }
  } else {
    if (static_cast<int>(options_.initial_q.size()) != n) {
      throw std::invalid_argument(fmt::format("{} has {} entries but robot '{}' has {} joints",
                                              options_.initial_q_origin, options_.initial_q.size(),
                                              robot.model.name, n));
    }
    for (int i = 0; i < n; ++i) {
      const model::Joint& j = robot.model.bodies[i].joint;
      const double q = options_.initial_q[static_cast<std::size_t>(i)];
      if (!std::isfinite(q)) {
        throw std::invalid_argument(fmt::format("{}[{}] (joint '{}') is not finite: {}",
                                                options_.initial_q_origin, i, j.name, q));
      }
      if (q < j.lower || q > j.upper) {
        throw std::invalid_argument(
            fmt::format("{}[{}] = {} is outside joint '{}''s range [{}, {}]",
                        options_.initial_q_origin, i, q, j.name, j.lower, j.upper));
      }
      q_initial_[i] = q;
    }
  }
  plant_.set_state(q_initial_, Eigen::VectorXd::Zero(n));
  q_hold_ = plant_.measurement().q;
  hold_epoch_ = gate_.fallback_epoch();
  held_input_.mode = InputMode::kTorque;
  held_input_.value = Eigen::VectorXd::Zero(n);

  session_ = options_.sender_id > 0 ? options_.sender_id : messages::random_session_id();
  // A fixed id in lockstep is for byte-identical runs, so its nonce is fixed too (a digest of
  // the start configuration): a replay of a run with the same id and configuration then meets
  // only the lockstep rules (docs/safety.md, the limit of the fixed-id lockstep mode).
  if (nonce) {
    nonce_ = *nonce;
  } else {
    nonce_ = options_.sender_id > 0 && options_.clock == ClockMode::kLockstep
                 ? fixed_session_nonce(session_, plant_, q_initial_)
                 : messages::random_nonce();
  }
  max_steps_ =
      options_.duration > 0.0 ? std::max<std::int64_t>(1, std::llround(options_.duration / dt)) : 0;

  state_.num_joints = n;
  state_.joint_names.clear();
  for (int i = 0; i < n; ++i) state_.joint_names.push_back(robot.model.bodies[i].joint.name);
}

std::int64_t PlantCore::stamp() const {
  if (options_.clock == ClockMode::kLockstep) {
    return std::llround(static_cast<double>(plant_.step_count()) * plant_.dt() * 1e6);
  }
  return clocks_.utime();
}

PlantView PlantCore::view() const {
  PlantView v;
  v.session = session_;
  v.nonce = nonce_;
  v.published_seq = state_seq_;
  v.now = now();
  return v;
}

void PlantCore::fail(const std::string& text) {
  failed_ = true;
  if (error_.empty()) error_ = text;
  if (options_.log != nullptr)
    fmt::print(options_.log, "{}: error: {}\n", options_.node_name, text);
}

void PlantCore::note_watchdog_trip() {
  capture_hold_if_engaged();
  if (options_.log != nullptr && gate_.num_watchdog_trips() <= kTripsLogged) {
    fmt::print(options_.log,
               "{}: watchdog: no command accepted for {:.3f} s; the fallback holds the arm "
               "where it is (trip {}); re-arm by answering a state with seq >= {}\n",
               options_.node_name, options_.watchdog_timeout, gate_.num_watchdog_trips(),
               gate_.rearm_from_seq());
  }
}

void PlantCore::capture_hold_if_engaged() {
  if (gate_.fallback_epoch() != hold_epoch_) {
    hold_epoch_ = gate_.fallback_epoch();
    q_hold_ = plant_.measurement().q;
  }
}

PlantNodeSummary PlantCore::summary() const {
  PlantNodeSummary s = summary_;
  s.steps = plant_.step_count();
  s.commands_applied = gate_.num_accepted();
  s.commands_refused = gate_.num_refused() + decode_refused_ + unauthenticated_;
  s.commands_ignored = gate_.num_duplicates();
  s.commands_unauthenticated = unauthenticated_;
  s.watchdog_trips = gate_.num_watchdog_trips();
  s.command_jumps_refused = gate_.num_seq_jumps_refused();
  s.command_resyncs = gate_.num_seq_resyncs();
  return s;
}

// ---------------------------------------------------------------------------------------------
// Outputs

bool PlantCore::publish_state() {
  const Measurement& meas = plant_.measurement();
  if (const std::string bad = describe_non_finite(meas, plant_.options().motors); !bad.empty()) {
    fail(
        fmt::format("the simulation produced a non-finite {} at step {} (sim t = {:.6f} s); "
                    "the state was not "
                    "published and the node stops. Lower plant.dt or raise plant.substeps in the "
                    "scenario, or check "
                    "the robot's actuator data",
                    bad, plant_.step_count(), plant_.time()));
    return false;
  }

  const std::int64_t sim_utime =
      std::llround(static_cast<double>(plant_.step_count()) * plant_.dt() * 1e6);
  if (payload_due_ || static_cast<double>(sim_utime - payload_sent_utime_) * 1e-6 >=
                          options_.payload_resend_period - 1e-9) {
    publish_payload();  // before the state it holds for, so a receiver has it by then
  }

  StateStamp st;
  st.utime = stamp();
  st.sender_id = session_;
  st.seq = state_seq_ + 1;
  st.session_nonce = nonce_;
  st.last_command_seq = applied_seq_;
  st.last_command_sender_id = applied_sender_;
  st.applied_mode = applied_mode_;
  st.lockstep = options_.clock == ClockMode::kLockstep;
  st.invalid_command = refused_since_publish_;
  st.paused = paused_;
  st.reset = reset_flag_;
  st.refused_before_gate = decode_refused_ + unauthenticated_;
  fill_state(state_, plant_, gate_, st);
  if (!publisher_.state(state_)) {
    failed_ = true;  // the publisher printed why
    if (error_.empty()) error_ = "the state could not be published";
    return false;
  }
  state_seq_ = state_.seq;
  refused_since_publish_ = false;
  reset_flag_ = false;
  last_publish_wall_ = now();
  gate_.published(state_seq_, last_publish_wall_);  // the late-command rule's clock
  ++summary_.states_published;
  return true;
}

void PlantCore::resend_state() {
  publisher_.state_again();
  last_publish_wall_ = now();
  ++summary_.state_resends;
}

void PlantCore::publish_payload() {
  arm_msgs::plant_payload_t& m = payload_;
  const Payload& p = plant_.payload();
  m.utime = stamp();
  m.sender_id = session_;
  m.seq = ++payload_seq_;
  m.sim_utime = payload_since_utime_;
  m.request_id = payload_request_;
  m.request_sender_id = payload_request_sender_;
  m.body = plant_.model().bodies.back().name;
  m.mass = p.mass;
  for (int k = 0; k < 3; ++k) m.com[k] = p.com[k];
  publisher_.payload(m);
  payload_sent_utime_ = std::llround(static_cast<double>(plant_.step_count()) * plant_.dt() * 1e6);
  payload_due_ = false;
  ++summary_.payload_messages;
}

void PlantCore::refuse(bool on_command, const char* type_name, std::int64_t sender,
                       std::int64_t seq, Reason reason, const std::string& field,
                       const std::string& text) {
  const std::int64_t count = on_command ? ++refused_on_command_ : ++refused_on_sim_;
  if (on_command) {
    refused_since_publish_ = true;
    last_refusal_ = text;
  } else {
    ++summary_.sim_controls_refused;
  }
  send_refusal(on_command ? channels_.command : channels_.sim_control, count, type_name, sender,
               seq, reason, field, text);
}

void PlantCore::refuse_objective(std::int64_t sender, std::int64_t seq, Reason reason,
                                 const std::string& field, const std::string& text) {
  // Not a command refusal: the state's refusal count and ARM_FLAG_INVALID_COMMAND stay the
  // commands' (as for sim controls).
  send_refusal(channels_.objective, ++summary_.objectives_refused, "task_objective_t", sender, seq,
               reason, field, text);
}

void PlantCore::send_refusal(const std::string& channel, std::int64_t count, const char* type_name,
                             std::int64_t sender, std::int64_t seq, Reason reason,
                             const std::string& field, const std::string& text) {
  arm_msgs::refusal_t& r = refusal_;
  r.utime = stamp();
  r.sender_id = session_;
  r.seq = ++refusal_seq_;
  r.node_name = options_.node_name;
  r.channel = channel;
  r.type_name = type_name;
  r.offending_sender_id = sender;
  r.offending_seq = seq;
  r.field = field;
  r.reason_code = static_cast<int>(reason);
  r.reason = text;
  r.num_refused = count;
  publisher_.refusal(r);
}

void PlantCore::apply_due_payloads() {
  const double t = plant_.time();
  while (!payloads_.empty() && payloads_.front().at <= t + 1e-9) {
    const PayloadEvent& e = payloads_.front();
    plant_.set_payload(e.mass, e.com);  // checked at construction
    payload_since_utime_ = std::llround(t * 1e6);
    payload_request_ = 0;
    payload_request_sender_ = 0;
    payload_due_ = true;
    ++summary_.payload_changes;
    payloads_.erase(payloads_.begin());
  }
}

void PlantCore::apply_due_obstacles() {
  const double t = plant_.time();
  while (!obstacle_events_.empty() && obstacle_events_.front().at <= t + 1e-9) {
    const ObstacleEvent& e = obstacle_events_.front();
    std::string why;
    if (!take_obstacles(e.obstacles, e.origin, &why) && options_.log != nullptr) {
      fmt::print(options_.log, "{}: {}: obstacles not taken: {}\n", options_.node_name, e.origin,
                 why);
    }
    // The version rule's objective in force is now the scenario's (the controller and the
    // planner take it under their own sessions; this core's stands for them).
    objective_sender_ = session_;
    objective_id_ = e.objective_id;
    objective_version_ = e.objective_version;
    obstacle_events_.erase(obstacle_events_.begin());
  }
}

bool PlantCore::take_obstacles(const std::vector<ContactObstacle>& obstacles,
                               const std::string& from, std::string* why) {
  try {
    if (!plant_.set_obstacles(obstacles)) return true;  // the same world: nothing to do
  } catch (const PlantError& e) {
    *why = e.what();
    return false;
  }
  ++summary_.obstacle_changes;
  if (options_.log != nullptr) {
    fmt::print(options_.log, "{}: t = {:.3f} s: {} obstacle(s) from {}\n", options_.node_name,
               plant_.time(), obstacles.size(), from);
  }
  return true;
}

bool PlantCore::step_once() {
  apply_due_payloads();
  apply_due_obstacles();
  const bool fallback = gate_.in_fallback();
  const Input* input = &held_input_;
  if (fallback) {
    const Measurement& meas = plant_.measurement();
    step_input_.mode = InputMode::kTorque;
    step_input_.value =
        fallback_torque(plant_.model(), data_, plant_.options().fallback, q_hold_, meas.q, meas.qd);
    input = &step_input_;
  }
  try {
    plant_.step(*input);
  } catch (const std::exception& e) {
    fail(fmt::format("plant step {} failed: {}; the node stops", plant_.step_count(), e.what()));
    return false;
  }
  applied_seq_ = gate_.command_seq();
  applied_sender_ = gate_.command_sender();
  applied_mode_ = fallback ? kModeTorque : static_cast<int>(held_input_.mode);
  if (paused_ && step_budget_ > 0) --step_budget_;
  return true;
}

// ---------------------------------------------------------------------------------------------
// Stepping

bool PlantCore::step_if_answered(bool* stepped) {
  if (stepped != nullptr) *stepped = false;
  if (failed_) return false;
  if (!answer_ready_ || !can_step()) return true;
  answer_ready_ = false;
  if (!step_once() || !publish_state()) return false;
  if (stepped != nullptr) *stepped = true;
  return true;
}

PlantCore::Lockstep PlantCore::poll_lockstep() {
  if (failed_) return Lockstep::kFailed;
  if (done()) return Lockstep::kDone;
  bool stepped = false;
  if (!step_if_answered(&stepped)) return Lockstep::kFailed;
  if (stepped) return Lockstep::kStepped;
  if (now() >= last_publish_wall_ + options_.resend_interval) {
    if (!answer_ready_) {
      resend_state();
    } else {
      last_publish_wall_ = now();  // answered but paused: nothing to re-send
    }
  }
  return failed_ ? Lockstep::kFailed : Lockstep::kWaiting;
}

bool PlantCore::realtime_tick() {
  if (failed_) return false;
  if (gate_.watchdog(view())) note_watchdog_trip();
  if (can_step() && !step_once()) return false;
  ++tick_;
  if (tick_ % decimation_ == 0 || done()) return publish_state();
  return true;
}

}  // namespace arm::plant
