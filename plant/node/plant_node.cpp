#include "plant_node.hpp"

#include <fmt/format.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <random>
#include <stdexcept>

#include "arm/messages/decode.hpp"
#include "arm/messages/node_support.hpp"
#include "arm/plant/fallback.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "command_fields.hpp"
#include "state_fill.hpp"
#include "wire_check.hpp"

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

using arm_msgs::arm_state_t;
using arm_msgs::sim_control_t;

constexpr int kRefusalsLogged = 5;  // per channel, then one line per kRefusalLogEvery
constexpr std::int64_t kRefusalLogEvery = 1000;
constexpr int kTripsLogged = 10;
constexpr double kMaxWaitSlice = 0.02;  // [s] longest single wait, so request_stop() is seen fast
constexpr double kMaxLag = 0.1;         // [s] realtime lag after which the loop resynchronises

CommandGateOptions gate_options(const model::RobotDescription& robot, const PlantOptions& plant,
                                const PlantNodeOptions& node) {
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

struct PlantNode::Wire {
  arm_msgs::arm_state_t state;
  arm_msgs::refusal_t refusal;
  arm_msgs::plant_payload_t payload;
  std::vector<std::uint8_t> state_bytes;  // the newest state as published (re-sent unchanged)
  std::vector<std::uint8_t> scratch;
};

PlantNode::PlantNode(lcm::LCM& lcm, const model::RobotDescription& robot,
                     const PlantOptions& plant_options, const PlantNodeOptions& options)
    : lcm_(lcm),
      options_(options),
      plant_(std::make_unique<Plant>(robot, plant_options)),
      data_(robot.model),
      gate_(gate_options(robot, plant_options, options)),
      wire_(std::make_unique<Wire>()) {
  const int n = plant_->dof();
  const double dt = plant_->dt();
  if (!lcm_.good())
    throw std::invalid_argument("the LCM instance is not usable (lcm.good() is false)");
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
  if (options_.prefix.empty()) options_.prefix = robot.model.name;
  if (!messages::valid_channel_prefix(options_.prefix)) {
    throw std::invalid_argument(fmt::format(
        "channel prefix '{}' may hold only letters, digits, '_', '-' and inner '/'; pass --prefix",
        options_.prefix));
  }
  ch_state_ = options_.prefix + "/ARM_STATE";
  ch_command_ = options_.prefix + "/ARM_COMMAND";
  ch_sim_ = options_.prefix + "/SIM_CONTROL";
  ch_refusal_ = options_.prefix + "/REFUSAL";
  ch_payload_ = options_.prefix + "/PLANT_PAYLOAD";
  if (!(options_.payload_resend_period > 0.0) || !std::isfinite(options_.payload_resend_period)) {
    throw std::invalid_argument(fmt::format("payload re-send period must be > 0 s, got {}",
                                            options_.payload_resend_period));
  }
  payloads_ = options_.payloads;
  for (const PayloadEvent& e : payloads_) {
    const std::string problem = payload_problem(*plant_, e.mass, e.com);
    if (!std::isfinite(e.at) || e.at < 0.0 || !problem.empty()) {
      throw std::invalid_argument(fmt::format(
          "{}: payload event: {}", e.origin,
          problem.empty() ? fmt::format("time {} s is not a finite number >= 0", e.at) : problem));
    }
  }
  std::stable_sort(payloads_.begin(), payloads_.end(),
                   [](const PayloadEvent& a, const PayloadEvent& b) { return a.at < b.at; });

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
  plant_->set_state(q_initial_, Eigen::VectorXd::Zero(n));
  q_hold_ = plant_->measurement().q;
  hold_epoch_ = gate_.fallback_epoch();
  held_input_.mode = InputMode::kTorque;
  held_input_.value = Eigen::VectorXd::Zero(n);

  session_ = options_.sender_id > 0 ? options_.sender_id : messages::random_session_id();
  // A fixed id in lockstep is for byte-identical runs, so its nonce is fixed too (a digest of
  // the start configuration): a replay of a run with the same id and configuration then meets
  // only the lockstep rules (docs/safety.md, the limit of the fixed-id lockstep mode).
  nonce_ = options_.sender_id > 0 && options_.clock == ClockMode::kLockstep
               ? fixed_session_nonce(session_, *plant_, q_initial_)
               : messages::random_nonce();
  max_steps_ =
      options_.duration > 0.0 ? std::max<std::int64_t>(1, std::llround(options_.duration / dt)) : 0;
  start_wall_ = messages::steady_seconds();

  auto& s = wire_->state;
  s.num_joints = n;
  s.joint_names.clear();
  for (int i = 0; i < n; ++i) s.joint_names.push_back(robot.model.bodies[i].joint.name);

  subscriptions_.push_back(lcm_.subscribe(ch_command_, &PlantNode::on_command, this));
  subscriptions_.back()->setQueueCapacity(options_.command_queue_capacity);
  subscriptions_.push_back(lcm_.subscribe(ch_sim_, &PlantNode::on_sim_control, this));
}

PlantNode::~PlantNode() {
  for (lcm::Subscription* sub : subscriptions_) {
    if (sub != nullptr) lcm_.unsubscribe(sub);
  }
}

double PlantNode::now() const { return messages::steady_seconds() - start_wall_; }

std::int64_t PlantNode::stamp() const {
  if (options_.clock == ClockMode::kLockstep) {
    return std::llround(static_cast<double>(plant_->step_count()) * plant_->dt() * 1e6);
  }
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

PlantView PlantNode::view() const {
  PlantView v;
  v.session = session_;
  v.nonce = nonce_;
  v.published_seq = state_seq_;
  v.now = now();
  return v;
}

bool PlantNode::can_step() const { return !paused_ || step_budget_ > 0; }
bool PlantNode::done() const { return max_steps_ > 0 && plant_->step_count() >= max_steps_; }

void PlantNode::note_watchdog_trip() {
  capture_hold_if_engaged();
  if (gate_.num_watchdog_trips() <= kTripsLogged) {
    fmt::print(stderr,
               "{}: watchdog: no command accepted for {:.3f} s; the fallback holds the arm "
               "where it is (trip {}); re-arm by answering a state with seq >= {}\n",
               options_.node_name, options_.watchdog_timeout, gate_.num_watchdog_trips(),
               gate_.rearm_from_seq());
  }
}

void PlantNode::capture_hold_if_engaged() {
  if (gate_.fallback_epoch() != hold_epoch_) {
    hold_epoch_ = gate_.fallback_epoch();
    q_hold_ = plant_->measurement().q;
  }
}

std::string PlantNode::banner() const {
  const model::Model& m = plant_->model();
  const PlantOptions& o = plant_->options();
  std::string joints;
  for (const auto& b : m.bodies) joints += (joints.empty() ? "" : ", ") + b.joint.name;
  return fmt::format(
             "{}: robot {} ({} joints: {}), {} clock, dt {} s x {} substeps ({}), motors {}, "
             "session {} (start nonce {:#018x}{}); "
             "publishes {} and {}, "
             "listens on {} and {}; watchdog {:.3f} s{}",
             options_.node_name, m.name, m.dof(), joints,
             options_.clock == ClockMode::kLockstep ? "lockstep" : "realtime", o.dt,
             plant_->substeps(), integrator_name(o.integrator), o.motors ? "on" : "off", session_,
             static_cast<std::uint64_t>(nonce_),
             options_.sender_id > 0 && options_.clock == ClockMode::kLockstep
                 ? ", fixed: lockstep with a fixed --sender-id"
                 : "",
             ch_state_, ch_refusal_, ch_command_, ch_sim_, options_.watchdog_timeout,
             options_.clock == ClockMode::kRealtime
                 ? fmt::format(", state every {} step(s) ({:.1f} Hz), {}", decimation_,
                               1.0 / (decimation_ * o.dt),
                               options_.max_command_age > 0.0
                                   ? fmt::format("commands answering a state older than "
                                                 "{:.3f} s refused",
                                                 options_.max_command_age)
                                   : std::string("no command age limit"))
                 : fmt::format(", re-send after {:.3f} s", options_.resend_interval)) +
         (options_.auth_key ? "; commands must be signed (authentication on)" : "");
}

PlantNodeSummary PlantNode::summary() const {
  PlantNodeSummary s = summary_;
  s.steps = plant_->step_count();
  s.commands_applied = gate_.num_accepted();
  s.commands_refused = gate_.num_refused() + decode_refused_ + unauthenticated_;
  s.commands_ignored = gate_.num_duplicates();
  s.commands_unauthenticated = unauthenticated_;
  s.watchdog_trips = gate_.num_watchdog_trips();
  s.command_jumps_refused = gate_.num_seq_jumps_refused();
  s.command_resyncs = gate_.num_seq_resyncs();
  return s;
}

std::string PlantNode::summary_line() const {
  const PlantNodeSummary s = summary();
  std::string line = fmt::format(
      "{}: {} steps ({:.3f} s sim), {} states ({} re-sent), commands applied {} / refused {} / "
      "re-sends ignored {}, "
      "watchdog trips {}, sim controls applied {} / refused {}",
      options_.node_name, s.steps, static_cast<double>(s.steps) * plant_->dt(), s.states_published,
      s.state_resends, s.commands_applied, s.commands_refused, s.commands_ignored, s.watchdog_trips,
      s.sim_controls_applied, s.sim_controls_refused);
  if (s.realtime_overruns > 0)
    line += fmt::format(", fell behind real time {} times", s.realtime_overruns);
  if (s.command_jumps_refused > 0 || s.command_resyncs > 0)
    line += fmt::format(", command seq jumps refused {} (re-syncs {})", s.command_jumps_refused,
                        s.command_resyncs);
  if (options_.auth_key)
    line += fmt::format(", unauthenticated commands {}", s.commands_unauthenticated);
  return line;
}

// ---------------------------------------------------------------------------------------------
// Publishing

bool PlantNode::publish_state() {
  const Measurement& meas = plant_->measurement();
  if (const std::string bad = describe_non_finite(meas, plant_->options().motors); !bad.empty()) {
    fmt::print(stderr,
               "{}: error: the simulation produced a non-finite {} at step {} (sim t = {:.6f} s); "
               "the state was not "
               "published and the node stops. Lower plant.dt or raise plant.substeps in the "
               "scenario, or check "
               "the robot's actuator data\n",
               options_.node_name, bad, plant_->step_count(), plant_->time());
    return false;
  }

  const std::int64_t sim_utime =
      std::llround(static_cast<double>(plant_->step_count()) * plant_->dt() * 1e6);
  if (payload_due_ || static_cast<double>(sim_utime - payload_sent_utime_) * 1e-6 >=
                          options_.payload_resend_period - 1e-9) {
    publish_payload();  // before the state it holds for, so a receiver has it by then
  }

  arm_state_t& s = wire_->state;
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
  fill_state(s, *plant_, gate_, st);

  const int size = s.getEncodedSize();
  wire_->state_bytes.resize(static_cast<std::size_t>(size));
  if (s.encode(wire_->state_bytes.data(), 0, size) != size ||
      lcm_.publish(ch_state_, wire_->state_bytes.data(), static_cast<unsigned int>(size)) != 0) {
    fmt::print(
        stderr,
        "{}: error: could not publish {} (LCM publish failed); check --lcm-url and the network\n",
        options_.node_name, ch_state_);
    return false;
  }
  state_seq_ = s.seq;
  refused_since_publish_ = false;
  reset_flag_ = false;
  last_publish_wall_ = now();
  gate_.published(state_seq_, last_publish_wall_);  // the late-command rule's clock
  ++summary_.states_published;
  return true;
}

void PlantNode::resend_state() {
  const auto size = static_cast<unsigned int>(wire_->state_bytes.size());
  lcm_.publish(ch_state_, wire_->state_bytes.data(), size);
  last_publish_wall_ = now();
  ++summary_.state_resends;
}

void PlantNode::refuse(const std::string& channel, const char* type_name, std::int64_t sender,
                       std::int64_t seq, Reason reason, const std::string& field,
                       const std::string& text) {
  const bool command = channel == ch_command_;
  const std::int64_t count = command ? ++refused_on_command_ : ++refused_on_sim_;
  if (command) {
    refused_since_publish_ = true;
  } else {
    ++summary_.sim_controls_refused;
  }
  arm_msgs::refusal_t& r = wire_->refusal;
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
  const int size = r.getEncodedSize();
  wire_->scratch.resize(static_cast<std::size_t>(size));
  if (r.encode(wire_->scratch.data(), 0, size) == size) {
    lcm_.publish(ch_refusal_, wire_->scratch.data(), static_cast<unsigned int>(size));
  }
  if (options_.log_refusals && (count <= kRefusalsLogged || count % kRefusalLogEvery == 0)) {
    fmt::print(stderr, "{}: refused {} #{} on {} (sender {}, seq {}): {} {}{}{}\n",
               options_.node_name, type_name, count, channel, sender, seq, reason_name(reason),
               field.empty() ? "" : field + ": ", text,
               count == kRefusalsLogged
                   ? fmt::format(" (further refusals are counted and published on {})", ch_refusal_)
                   : "");
  }
}

// ---------------------------------------------------------------------------------------------
// Handlers

void PlantNode::on_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  if (auto bad = command_counts_problem(rbuf->data, static_cast<int>(rbuf->data_size),
                                        arm_msgs::arm_command_t::getHash())) {
    ++decode_refused_;
    refuse(channel, "arm_command_t", 0, -1, Reason::kDecodeFailed, "", *bad);
    return;
  }
  std::string why;
  const auto msg = messages::decode<arm_msgs::arm_command_t>(
      rbuf->data, static_cast<int>(rbuf->data_size), &why);
  if (!msg) {
    ++decode_refused_;
    refuse(channel, "arm_command_t", 0, -1, Reason::kDecodeFailed, "", why);
    return;
  }
  if (options_.auth_key) {
    const messages::AuthResult a = messages::verify(*msg, *options_.auth_key, channel);
    if (a != messages::AuthResult::kOk) {
      ++unauthenticated_;
      refuse(channel, "arm_command_t", msg->sender_id, msg->seq, Reason::kUnauthenticated, "mac",
             messages::describe(a));
      return;
    }
  }
  const CommandFields f = command_fields(*msg);
  const std::int64_t trips = gate_.num_watchdog_trips();
  const Decision d = gate_.offer(f, view());
  if (gate_.num_watchdog_trips() != trips) note_watchdog_trip();  // tripped by this command
  switch (d.verdict) {
    case Verdict::kAccepted:
      if (f.armed) {
        held_input_.mode = f.mode == kModeVoltage ? InputMode::kVoltage : InputMode::kTorque;
        held_input_.value = Eigen::Map<const Eigen::VectorXd>(msg->value.data(), plant_->dof());
      }
      capture_hold_if_engaged();
      if (options_.clock == ClockMode::kLockstep) answer_ready_ = true;
      break;
    case Verdict::kIgnoredDuplicate:
      break;
    case Verdict::kRefused:
      refuse(channel, "arm_command_t", msg->sender_id, msg->seq, d.reason, d.field, d.text);
      break;
  }
}

void PlantNode::on_sim_control(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const char* type = "sim_control_t";
  if (auto bad = sim_control_counts_problem(rbuf->data, static_cast<int>(rbuf->data_size),
                                            sim_control_t::getHash())) {
    refuse(channel, type, 0, -1, Reason::kDecodeFailed, "", *bad);
    return;
  }
  std::string why;
  const auto msg =
      messages::decode<sim_control_t>(rbuf->data, static_cast<int>(rbuf->data_size), &why);
  if (!msg) {
    refuse(channel, type, 0, -1, Reason::kDecodeFailed, "", why);
    return;
  }
  const sim_control_t& m = *msg;
  auto no = [&](Reason reason, const std::string& field, const std::string& text) {
    refuse(channel, type, m.sender_id, m.seq, reason, field, text);
  };
  if (m.sender_id <= 0)
    return no(Reason::kOutOfRange, "sender_id",
              fmt::format("sender_id must be > 0, got {}", m.sender_id));
  if (m.seq < 0)
    return no(Reason::kOutOfRange, "seq", fmt::format("seq must be >= 0, got {}", m.seq));
  if (m.request_id <= 0) {
    return no(Reason::kOutOfRange, "request_id",
              fmt::format("request_id must be > 0, got {}", m.request_id));
  }
  auto known = std::find_if(sim_senders_.begin(), sim_senders_.end(),
                            [&](const auto& p) { return p.first == m.sender_id; });
  if (known != sim_senders_.end() && m.seq <= known->second) {
    return no(Reason::kStale, "seq",
              fmt::format("seq {} is not above {}, the last seq accepted from sender {}", m.seq,
                          known->second, m.sender_id));
  }
  const int n = plant_->dof();
  switch (m.action) {
    case sim_control_t::ACTION_PAUSE:
      paused_ = true;
      step_budget_ = 0;
      break;
    case sim_control_t::ACTION_RESUME:
      paused_ = false;
      step_budget_ = 0;
      break;
    case sim_control_t::ACTION_STEP:
      if (m.step_count < 1) {
        return no(Reason::kOutOfRange, "step_count",
                  fmt::format("step_count must be >= 1, got {}", m.step_count));
      }
      if (!paused_) {
        return no(Reason::kNotAllowed, "action",
                  "ACTION_STEP while running; send ACTION_PAUSE first, then ACTION_STEP");
      }
      step_budget_ += m.step_count;
      break;
    case sim_control_t::ACTION_RESET:
      apply_reset(q_initial_, Eigen::VectorXd::Zero(n));
      break;
    case sim_control_t::ACTION_SET_STATE: {
      if (m.num_joints != n) {
        return no(
            Reason::kSizeMismatch, "num_joints",
            fmt::format("ACTION_SET_STATE has {} joints but the plant has {}", m.num_joints, n));
      }
      const model::Model& model = plant_->model();
      for (int i = 0; i < n; ++i) {
        const model::Joint& j = model.bodies[i].joint;
        const double q = m.q[static_cast<std::size_t>(i)], qd = m.qd[static_cast<std::size_t>(i)];
        if (!std::isfinite(q))
          return no(Reason::kNotFinite, fmt::format("q[{}]", i), fmt::format("q[{}] is {}", i, q));
        if (!std::isfinite(qd)) {
          return no(Reason::kNotFinite, fmt::format("qd[{}]", i),
                    fmt::format("qd[{}] is {}", i, qd));
        }
        if (q < j.lower || q > j.upper) {
          return no(Reason::kOutOfRange, fmt::format("q[{}]", i),
                    fmt::format("q[{}] = {} is outside joint '{}''s range [{}, {}]", i, q, j.name,
                                j.lower, j.upper));
        }
        if (std::abs(qd) > j.velocity_limit) {
          return no(Reason::kOutOfRange, fmt::format("qd[{}]", i),
                    fmt::format("|qd[{}]| = {} exceeds joint '{}''s velocity limit {}", i,
                                std::abs(qd), j.name, j.velocity_limit));
        }
      }
      apply_reset(Eigen::Map<const Eigen::VectorXd>(m.q.data(), n),
                  Eigen::Map<const Eigen::VectorXd>(m.qd.data(), n));
      break;
    }
    case sim_control_t::ACTION_SET_PAYLOAD: {
      const Eigen::Vector3d com(m.payload_com[0], m.payload_com[1], m.payload_com[2]);
      const std::string problem = payload_problem(*plant_, m.payload_mass, com);
      if (!problem.empty()) {
        const bool mass_bad = problem.rfind("payload_mass", 0) == 0;
        return no(std::isfinite(mass_bad ? m.payload_mass : com.sum()) ? Reason::kOutOfRange
                                                                       : Reason::kNotFinite,
                  mass_bad ? "payload_mass" : "payload_com", problem);
      }
      plant_->set_payload(m.payload_mass, com);
      payload_since_utime_ = std::llround(plant_->time() * 1e6);
      payload_request_ = m.request_id;
      payload_request_sender_ = m.sender_id;
      payload_due_ = true;
      ++summary_.payload_changes;
      break;
    }
    default:
      return no(Reason::kUnknownCode, "action",
                fmt::format("action {} is not ACTION_PAUSE (1), RESUME (2), STEP (3), RESET (4), "
                            "SET_STATE (5) or SET_PAYLOAD (6)",
                            m.action));
  }
  if (known != sim_senders_.end()) {
    known->second = m.seq;
  } else {
    if (sim_senders_.size() >= 64) sim_senders_.erase(sim_senders_.begin());
    sim_senders_.emplace_back(m.sender_id, m.seq);
  }
  ++summary_.sim_controls_applied;
}

void PlantNode::apply_reset(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  plant_->set_state(q, qd);
  gate_.reset(view());
  capture_hold_if_engaged();
  applied_seq_ = -1;
  applied_sender_ = 0;
  applied_mode_ = 0;
  reset_flag_ = true;
  if (options_.clock == ClockMode::kLockstep) {
    // The state being waited for is obsolete: publish the new one and wait for its answer.
    answer_ready_ = false;
    if (!publish_state()) failed_ = true;
  }
}

// ---------------------------------------------------------------------------------------------
// Loop

void PlantNode::publish_payload() {
  arm_msgs::plant_payload_t& m = wire_->payload;
  const Payload& p = plant_->payload();
  m.utime = stamp();
  m.sender_id = session_;
  m.seq = ++payload_seq_;
  m.sim_utime = payload_since_utime_;
  m.request_id = payload_request_;
  m.request_sender_id = payload_request_sender_;
  m.body = plant_->model().bodies.back().name;
  m.mass = p.mass;
  for (int k = 0; k < 3; ++k) m.com[k] = p.com[k];
  lcm_.publish(ch_payload_, &m);
  payload_sent_utime_ =
      std::llround(static_cast<double>(plant_->step_count()) * plant_->dt() * 1e6);
  payload_due_ = false;
  ++summary_.payload_messages;
}

void PlantNode::apply_due_payloads() {
  const double t = plant_->time();
  while (!payloads_.empty() && payloads_.front().at <= t + 1e-9) {
    const PayloadEvent& e = payloads_.front();
    plant_->set_payload(e.mass, e.com);  // checked at construction
    payload_since_utime_ = std::llround(t * 1e6);
    payload_request_ = 0;
    payload_request_sender_ = 0;
    payload_due_ = true;
    ++summary_.payload_changes;
    payloads_.erase(payloads_.begin());
  }
}

bool PlantNode::step_once() {
  apply_due_payloads();
  const bool fallback = gate_.in_fallback();
  const Input* input = &held_input_;
  if (fallback) {
    const Measurement& meas = plant_->measurement();
    step_input_.mode = InputMode::kTorque;
    step_input_.value = fallback_torque(plant_->model(), data_, plant_->options().fallback, q_hold_,
                                        meas.q, meas.qd);
    input = &step_input_;
  }
  try {
    plant_->step(*input);
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}: error: plant step {} failed: {}; the node stops\n", options_.node_name,
               plant_->step_count(), e.what());
    return false;
  }
  applied_seq_ = gate_.command_seq();
  applied_sender_ = gate_.command_sender();
  applied_mode_ = fallback ? kModeTorque : static_cast<int>(held_input_.mode);
  if (paused_ && step_budget_ > 0) --step_budget_;
  if (options_.progress_interval > 0.0) report_progress();
  return true;
}

void PlantNode::report_progress() {
  const double t = now();
  if (t - last_progress_wall_ < options_.progress_interval) return;
  const std::int64_t steps = plant_->step_count();
  const double wall = t - last_progress_wall_;
  const double rate = static_cast<double>(steps - last_progress_steps_) / wall;  // [steps/s]
  const double sim = static_cast<double>(steps) * plant_->dt();
  const std::string of =
      max_steps_ > 0 ? fmt::format(" of {:.3f} s", static_cast<double>(max_steps_) * plant_->dt())
                     : std::string();
  fmt::print(stderr,
             "{}: progress: t = {:.3f} s sim{}, {:.0f} steps/s, real-time factor {:.2f}, commands "
             "applied {}, refused {}\n",
             options_.node_name, sim, of, rate, rate * plant_->dt(), gate_.num_accepted(),
             gate_.num_refused() + decode_refused_ + unauthenticated_);
  last_progress_wall_ = t;
  last_progress_steps_ = steps;
}

void PlantNode::drain(int limit) {
  for (int k = 0; k < limit && !failed_; ++k) {
    const int r = lcm_.handleTimeout(0);
    if (r <= 0) {
      if (r < 0) {
        fmt::print(stderr, "{}: error: LCM handle failed; check --lcm-url\n", options_.node_name);
        failed_ = true;
      }
      return;
    }
  }
}

void PlantNode::wait_and_handle(double deadline) {
  const int fd = lcm_.getFileno();
  const bool lockstep = options_.clock == ClockMode::kLockstep;
  while (!stop_.load(std::memory_order_relaxed) && !failed_) {
    const double remaining = deadline - now();
    if (remaining <= 0.0) return;
    const double wait = std::min(remaining, kMaxWaitSlice);
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(wait);
    ts.tv_nsec = static_cast<long>((wait - static_cast<double>(ts.tv_sec)) * 1e9);
    pollfd p{fd, POLLIN, 0};
    const int r = ppoll(&p, 1, &ts, nullptr);
    if (r < 0) {
      if (errno == EINTR) continue;
      fmt::print(stderr, "{}: error: waiting on the LCM socket failed: {}\n", options_.node_name,
                 std::strerror(errno));
      failed_ = true;
      return;
    }
    if (r == 0) continue;
    if (lcm_.handleTimeout(0) < 0) {
      fmt::print(stderr, "{}: error: LCM handle failed; check --lcm-url\n", options_.node_name);
      failed_ = true;
      return;
    }
    if (lockstep) return;  // let the loop look at what changed (an answer, a reset)
  }
}

int PlantNode::run() {
  const int rc = options_.clock == ClockMode::kLockstep ? run_lockstep() : run_realtime();
  return failed_ ? 3 : rc;
}

bool PlantNode::begin_lockstep() {
  drain();  // anything that arrived before the first state meets the start guard
  return !failed_ && publish_state();
}

PlantNode::LockstepPoll PlantNode::poll_lockstep() {
  if (failed_) return LockstepPoll::kFailed;
  if (stop_.load(std::memory_order_relaxed) || done()) return LockstepPoll::kDone;
  if (answer_ready_ && can_step()) {
    answer_ready_ = false;
    if (!step_once() || !publish_state()) return LockstepPoll::kFailed;
    return LockstepPoll::kStepped;
  }
  if (now() >= last_publish_wall_ + options_.resend_interval) {
    if (!answer_ready_) {
      resend_state();
    } else {
      last_publish_wall_ = now();  // answered but paused: nothing to re-send
    }
  }
  return failed_ ? LockstepPoll::kFailed : LockstepPoll::kWaiting;
}

int PlantNode::run_lockstep() {
  if (!begin_lockstep()) return 3;
  for (;;) {
    switch (poll_lockstep()) {
      case LockstepPoll::kFailed:
        return 3;
      case LockstepPoll::kDone:
        return failed_ ? 3 : 0;
      case LockstepPoll::kStepped:
        break;
      case LockstepPoll::kWaiting:
        wait_and_handle(last_publish_wall_ + options_.resend_interval);
        break;
    }
  }
}

int PlantNode::run_realtime() {
  const double dt = plant_->dt();
  drain();
  if (failed_ || !publish_state()) return 3;
  double next_tick = now() + dt;
  std::int64_t tick = 0;
  while (!stop_.load(std::memory_order_relaxed) && !failed_ && !done()) {
    wait_and_handle(next_tick);
    if (stop_.load(std::memory_order_relaxed) || failed_) break;
    const double t = now();
    if (t < next_tick) continue;
    drain(64);  // also when behind real time (then wait_and_handle returns at once)
    const PlantView v = view();
    if (gate_.watchdog(v)) note_watchdog_trip();
    if (can_step() && !step_once()) return 3;
    ++tick;
    if (tick % decimation_ == 0 || done()) {
      if (!publish_state()) return 3;
    }
    next_tick += dt;
    if (t - next_tick > kMaxLag) {
      ++summary_.realtime_overruns;
      if (!warned_behind_) {
        warned_behind_ = true;
        fmt::print(
            stderr,
            "{}: warning: the loop is {:.3f} s behind real time (a step takes longer than dt = {} "
            "s, or "
            "the machine is busy); it skips ahead. Raise plant.dt, lower plant.substeps or use "
            "--clock lockstep\n",
            options_.node_name, t - next_tick, dt);
      }
      next_tick = t + dt;
    }
  }
  return failed_ ? 3 : 0;
}

}  // namespace arm::plant
