#include "controller_node.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <limits>
#include <random>
#include <stdexcept>

#include "arm/controller/certificate.hpp"
#include "arm/controller/reference_trajectory.hpp"
#include "arm/controller/registry.hpp"
#include "arm/messages/decode.hpp"
#include "arm/messages/node_support.hpp"
#include "arm/messages/refusal_fill.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/parameter_estimate_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "controller_wire.hpp"
#include "objective_input.hpp"
#include "reference_decoder.hpp"
#include "reference_input.hpp"

namespace arm::controller {

namespace {

using arm_msgs::arm_state_t;
using arm_msgs::controller_select_t;
using arm_msgs::controller_status_t;
using arm_msgs::lyapunov_report_t;
using arm_msgs::reference_trajectory_t;
using arm_msgs::refusal_t;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kRefusalsLogged = 5;
constexpr int kMaxScheduled = 64;       // scheduled bus requests held at once (a bound on memory)
constexpr double kMaxWaitSlice = 0.02;  // [s] longest blocking wait in run()
constexpr int kLimitFlags =
    int{arm_state_t::JOINT_FLAG_AT_LOWER_LIMIT} | int{arm_state_t::JOINT_FLAG_AT_UPPER_LIMIT};

using Knot = TrajectoryKnot;
// References on the decoding thread at most (waiting or in progress): a sender publishing new
// multi-megabyte versions faster than they decode gets refusals, not an unbounded queue.
constexpr std::size_t kReferencesWaiting = 4;

// `k` is `held` again, or older: same sender and trajectory, version not higher (a re-send).
bool not_newer(const wire::ReferenceKey& k, const wire::ReferenceKey& held) {
  return k.sender_id == held.sender_id && k.trajectory_id == held.trajectory_id &&
         k.version <= held.version;
}

}  // namespace

struct ControllerNode::Wire {
  arm_msgs::arm_command_t command{};
  controller_status_t status;
  lyapunov_report_t lyapunov;
  refusal_t refusal;
  arm_msgs::stall_event_t stall;
  arm_msgs::parameter_estimate_t estimate;
  std::vector<std::uint8_t> command_bytes;  // the newest command as published (lockstep cache)
  std::vector<std::uint8_t> scratch;
  // the trajectory followed
  std::int64_t traj_sender = 0, traj_id = 0;
  std::int32_t traj_version = -1;
  std::int64_t traj_start_utime = 0;  // 0: resolve at the next state
  std::vector<Knot> knots;
  Interpolation interpolation = Interpolation::kHold;
  bool traj_changed = false;      // V is not differenced across a change of reference
  bool traj_stepped = false;      // held in steps: not continuously differentiable
  double traj_speed_bound = 0.0;  // [rad/s] delta_0 of the stored trajectory (Theorem 4)
};

ControllerNode::ControllerNode(lcm::LCM& lcm, const model::RobotDescription& robot,
                               const ControllerNodeOptions& options)
    : lcm_(lcm),
      options_(options),
      robot_(robot),
      wire_(std::make_unique<Wire>()),
      monitor_(options.lyapunov_monitor),
      rest_(options.rest),
      objectives_(std::make_unique<ObjectiveInput>(robot_.model)),
      stall_(options.stall) {
  const int n = robot_.model.dof();
  if (!lcm_.good()) throw std::invalid_argument("the LCM instance is not usable");
  if (!(options_.state_timeout > 0.0) || !std::isfinite(options_.state_timeout)) {
    throw std::invalid_argument(fmt::format(
        "--state-timeout must be a positive number of seconds, got {}", options_.state_timeout));
  }
  if (options_.max_state_jump < 1) {
    throw std::invalid_argument(
        fmt::format("--max-state-jump must be >= 1 (state seqs), got {}", options_.max_state_jump));
  }
  state_stream_ = messages::LiveSequence(
      {.max_jump = options_.max_state_jump, .timeout = options_.state_timeout});
  if (!(options_.status_period > 0.0) || !std::isfinite(options_.status_period)) {
    throw std::invalid_argument(fmt::format(
        "--status-period must be a positive number of seconds, got {}", options_.status_period));
  }
  if (!(options_.dt > 0.0) || !std::isfinite(options_.dt)) {
    throw std::invalid_argument(fmt::format("--dt must be > 0 s, got {}", options_.dt));
  }
  if (options_.lyapunov_every < 1) {
    throw std::invalid_argument(
        fmt::format("--lyapunov-every must be >= 1 (cycles), got {}", options_.lyapunov_every));
  }
  if (!(options_.envelope_domain > 0.0) || !(options_.disturbance_bound >= 0.0)) {
    throw std::invalid_argument(
        fmt::format("--envelope-domain must be > 0 and --disturbance-bound >= 0, got {} and {}",
                    options_.envelope_domain, options_.disturbance_bound));
  }
  if (!(options_.max_torque_jump > 0.0)) {
    throw std::invalid_argument(
        fmt::format("--max-torque-jump must be > 0 N m, got {}", options_.max_torque_jump));
  }
  if (auto bad = stall_options_problem(options_.stall)) throw std::invalid_argument(*bad);
  if (auto bad = rest_options_problem(options_.rest)) throw std::invalid_argument(*bad);
  if (!(options_.lyapunov_monitor.absolute_floor >= 0.0) ||
      !std::isfinite(options_.lyapunov_monitor.absolute_floor)) {
    throw std::invalid_argument(fmt::format("--lyapunov-floor must be >= 0 (V's unit), got {}",
                                            options_.lyapunov_monitor.absolute_floor));
  }
  if (!(options_.stall_resend_period >= 0.0) || !std::isfinite(options_.stall_resend_period)) {
    throw std::invalid_argument(
        fmt::format("--stall-resend-period must be >= 0 s, got {}", options_.stall_resend_period));
  }
  if (options_.prefix.empty()) options_.prefix = robot_.model.name;
  if (!messages::valid_channel_prefix(options_.prefix)) {
    throw std::invalid_argument(fmt::format(
        "channel prefix '{}' may hold only letters, digits, '_', '-' and inner '/'; pass --prefix",
        options_.prefix));
  }
  if (!options_.set_point.empty()) {
    if (static_cast<int>(options_.set_point.size()) != n) {
      throw std::invalid_argument(
          fmt::format("--set-point has {} entries but robot '{}' has {} joints",
                      options_.set_point.size(), robot_.model.name, n));
    }
    set_point_ = Eigen::Map<const Eigen::VectorXd>(options_.set_point.data(), n);
    if (!set_point_.allFinite()) throw std::invalid_argument("--set-point has a non-finite entry");
  }

  ControlContext context;
  context.model = controller_belief(robot_.model, options_.model_error);  // throws on bad values
  context.robot_model = robot_.model;
  truth_ = robot_.model;
  context.dt = options_.dt;
  switch_ = std::make_unique<LawSwitch>(default_registry(), context, options_.max_torque_jump);
  if (options_.guard) {
    if (auto bad = certificate_guard_problem(*options_.guard, context, "--guard")) {
      throw std::invalid_argument(*bad);
    }
    guard_.emplace(*options_.guard);
  }

  session_ = options_.sender_id > 0 ? options_.sender_id : messages::random_session_id();
  if (!options_.law.empty()) {
    // Validate now (so a bad --law fails at start with its reason); activation at the first state.
    if (!default_registry().contains(options_.law)) {
      std::string known;
      for (const auto& name : default_registry().names())
        known += (known.empty() ? "" : ", ") + name;
      throw std::invalid_argument(
          fmt::format("unknown law '{}' (--law); known laws: {}", options_.law, known));
    }
    auto probe = default_registry().create(options_.law);
    const ConfigureResult c = probe->configure(context, options_.parameters);
    if (!c.ok) throw std::invalid_argument(fmt::format("--law {}: {}", options_.law, c.reason));
    Timed t;
    t.action = controller_select_t::ACTION_SELECT;
    t.law = options_.law;
    t.values = options_.parameters;
    t.origin = "--law";
    schedule(std::move(t));
  }

  // Scenario events: checked now (a bad event fails at start, naming where it came from), applied
  // at the first state at or after their time.
  for (std::size_t i = 0; i < options_.schedule.size(); ++i) {
    const ScheduledEvent& e = options_.schedule[i];
    const std::string where = e.origin.empty() ? fmt::format("schedule[{}]", i) : e.origin;
    if (!std::isfinite(e.at) || e.at < 0.0) {
      throw std::invalid_argument(fmt::format(
          "{}: event time must be a finite number of seconds >= 0, got {}", where, e.at));
    }
    Timed t;
    t.apply_utime = std::llround(e.at * 1e6);
    t.sim_clock = true;
    t.sender = session_;
    t.request_id = static_cast<std::int64_t>(i) + 1;
    t.origin = where;
    if (e.kind == ScheduledEvent::Kind::kSetPoint) {
      if (static_cast<int>(e.set_point.size()) != n) {
        throw std::invalid_argument(
            fmt::format("{}: set point has {} entries but robot '{}' has {}", where,
                        e.set_point.size(), robot_.model.name, n));
      }
      t.set_point = true;
      t.q = Eigen::Map<const Eigen::VectorXd>(e.set_point.data(), n);
      if (!t.q.allFinite()) {
        throw std::invalid_argument(fmt::format("{}: set point has a non-finite entry", where));
      }
    } else if (e.kind == ScheduledEvent::Kind::kObjective) {
      if (!e.objective) throw std::invalid_argument(fmt::format("{}: no objective", where));
      try {
        planner::validate(*e.objective, robot_.model);
      } catch (const planner::ObjectiveError& err) {
        throw std::invalid_argument(fmt::format("{}: objective: {}", where, err.what()));
      }
      t.objective = e.objective;
    } else {
      if (!default_registry().contains(e.law)) {
        throw std::invalid_argument(fmt::format("{}: unknown law '{}'", where, e.law));
      }
      auto probe = default_registry().create(e.law);
      const ConfigureResult c = probe->configure(context, e.parameters);
      if (!c.ok) throw std::invalid_argument(fmt::format("{}: law {}: {}", where, e.law, c.reason));
      t.action = controller_select_t::ACTION_SELECT;
      t.law = e.law;
      t.values = e.parameters;
    }
    schedule(std::move(t));
  }

  start_wall_ = messages::steady_seconds();
  last_state_wall_ = wall();
  last_status_wall_ = wall();
  state_.q = Eigen::VectorXd::Zero(n);
  state_.qd = Eigen::VectorXd::Zero(n);
  joint_flags_.assign(static_cast<std::size_t>(n), 0);
  for (const auto& body : robot_.model.bodies) joint_names_.push_back(body.joint.name);
  if (options_.clock == ControllerClock::kRealtime && options_.async_reference_bytes > 0) {
    decoder_ = std::make_unique<ReferenceDecoder>(
        robot_.model.name, joint_names_, kReferencesWaiting, options_.reference_decode_hook);
  }

  ch_state_ = options_.prefix + "/ARM_STATE";
  ch_command_ = options_.prefix + "/ARM_COMMAND";
  ch_select_ = options_.prefix + "/CONTROLLER_SELECT";
  ch_reference_ = options_.prefix + "/ARM_REFERENCE";
  ch_status_ = options_.prefix + "/CONTROLLER_STATUS";
  ch_lyapunov_ = options_.prefix + "/LYAPUNOV";
  ch_refusal_ = options_.prefix + "/REFUSAL";
  ch_objective_ = options_.prefix + "/ARM_OBJECTIVE";
  ch_stall_ = options_.prefix + "/ARM_STALL";
  ch_payload_ = options_.prefix + "/PLANT_PAYLOAD";
  ch_estimate_ = options_.prefix + "/PARAMETER_ESTIMATE";
  subscriptions_.push_back(lcm_.subscribe(ch_state_, &ControllerNode::on_state, this));
  subscriptions_.back()->setQueueCapacity(options_.state_queue_capacity);
  subscriptions_.push_back(lcm_.subscribe(ch_select_, &ControllerNode::on_select, this));
  subscriptions_.push_back(lcm_.subscribe(ch_reference_, &ControllerNode::on_reference, this));
  subscriptions_.push_back(lcm_.subscribe(ch_objective_, &ControllerNode::on_objective, this));
  subscriptions_.push_back(lcm_.subscribe(ch_payload_, &ControllerNode::on_payload, this));
}

ControllerNode::~ControllerNode() {
  for (lcm::Subscription* s : subscriptions_) {
    if (s != nullptr) lcm_.unsubscribe(s);
  }
}

double ControllerNode::wall() const { return messages::steady_seconds() - start_wall_; }

std::int64_t ControllerNode::stamp() const {
  if (options_.clock == ControllerClock::kLockstep) return state_utime_;
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string ControllerNode::banner() const {
  return fmt::format(
             "{}: robot {} ({} joints), {} clock, session {}, law {}; listens on {}, {}, {}, {}; "
             "publishes {}, {}, {}, {}, {}; torque-jump bound {} N m, state timeout {} s",
             options_.node_name, robot_.model.name, robot_.model.dof(),
             options_.clock == ControllerClock::kLockstep ? "lockstep" : "realtime", session_,
             options_.law.empty() ? "none" : options_.law, ch_state_, ch_select_, ch_reference_,
             ch_objective_, ch_command_, ch_status_, ch_lyapunov_, ch_stall_, ch_refusal_,
             options_.max_torque_jump, options_.state_timeout) +
         (guard_ ? fmt::format("; certificate guard: {} after {} CERT_VIOLATED reports{}",
                               options_.guard->law, options_.guard->violations,
                               options_.guard->envelope ? " or an envelope exit" : "")
                 : std::string()) +
         (options_.auth_key ? "; commands signed, selections must be signed (authentication on)"
                            : "");
}

std::string ControllerNode::summary_line() const {
  const auto& c = counters_;
  return fmt::format(
             "{}: {} cycles, commands sent {} ({} re-sent), states missed {}, inputs refused {}, "
             "selections answered {} (swaps {}, refused {}), state timeouts {}, law faults {}, "
             "certificate violations {}, objectives {}, stalls {} (re-sent {})",
             options_.node_name, c.cycles, c.commands_sent, c.command_resends, c.states_missed,
             c.inputs_refused, c.selects_answered, switch_->num_swaps(), switch_->num_refusals(),
             c.state_timeouts, c.law_faults, c.lyapunov_violations, c.objectives_accepted,
             c.stalls_reported, c.stall_resends) +
         (c.selects_replayed > 0 ? fmt::format(", replayed selections {}", c.selects_replayed)
                                 : std::string()) +
         (c.state_jumps_refused > 0 || c.state_resyncs > 0
              ? fmt::format(", state seq jumps refused {} (re-syncs {})", c.state_jumps_refused,
                            c.state_resyncs)
              : std::string()) +
         (options_.auth_key
              ? fmt::format(", unauthenticated selections {}", c.selects_unauthenticated)
              : std::string()) +
         (guard_ && guard_->tripped()
              ? fmt::format(", certificate guard tripped at t = {:.4f} s ({})",
                            guard_->trip()->time, guard_->trip()->text)
              : std::string()) +
         (c.references_decoded_aside > 0 || c.references_busy > 0
              ? fmt::format(", references decoded aside {} (refused as busy {})",
                            c.references_decoded_aside, c.references_busy)
              : std::string());
}

void ControllerNode::refuse(const std::string& channel, const char* type, std::int64_t sender,
                            std::int64_t seq, int reason, const std::string& field,
                            const std::string& text) {
  ++counters_.inputs_refused;
  messages::fill_refusal(wire_->refusal, stamp(), session_, ++refusal_seq_, options_.node_name,
                         counters_.inputs_refused,
                         {channel, type, sender, seq, reason, field, text},
                         options_.log ? kRefusalsLogged : 0);
  lcm_.publish(ch_refusal_, &wire_->refusal);
}

// ---------------------------------------------------------------------------------------------
// Reference

Reference ControllerNode::reference_at(std::int64_t utime) {
  Reference ref;
  const int n = robot_.model.dof();
  Wire& w = *wire_;
  if (w.knots.empty()) {
    ref.q = set_point_;
    ref.qd = Eigen::VectorXd::Zero(n);
    ref.qdd = Eigen::VectorXd::Zero(n);
  } else {
    if (w.traj_start_utime == 0) w.traj_start_utime = utime;  // "start now"
    const double t = static_cast<double>(utime - w.traj_start_utime) * 1e-6;
    ref = sample_trajectory(w.knots, w.interpolation, t);
  }
  ref.objective = objectives_->current();
  return ref;
}

void ControllerNode::on_objective(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const ObjectiveInput::Outcome r =
      objectives_->receive(rbuf->data, static_cast<int>(rbuf->data_size));
  if (r.kind == ObjectiveInput::Outcome::Kind::kRefused) {
    refuse(channel, "task_objective_t", r.sender, r.seq, r.reason_code, r.field, r.text);
    return;
  }
  if (r.kind == ObjectiveInput::Outcome::Kind::kResend) return;
  ++counters_.objectives_accepted;
  objective_changed_ = true;
  stall_.reset();
  if (options_.log)
    fmt::print(stderr, "{}: objective {} v{} from sender {} ({} terms, {} obstacles)\n",
               options_.node_name, objectives_->id(), objectives_->version(), r.sender,
               objectives_->current()->terms.size(), objectives_->current()->obstacles.size());
  publish_status();
}

// The plant's payload: the truth on PARAMETER_ESTIMATE is the robot file's model plus it, and so
// is the robot model the laws judge their certificates against (the commands do not change).
void ControllerNode::on_payload(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const char* type = "plant_payload_t";
  std::string why;
  const auto m = messages::decode<arm_msgs::plant_payload_t>(
      rbuf->data, static_cast<int>(rbuf->data_size), &why);
  if (!m) {
    refuse(channel, type, 0, -1, refusal_t::REASON_DECODE_FAILED, "", why);
    return;
  }
  if (m->sender_id == payload_sender_ && m->seq <= payload_seq_) return;  // older or repeated
  const Eigen::Vector3d com(m->com[0], m->com[1], m->com[2]);
  if (!std::isfinite(m->mass) || !com.allFinite()) {
    refuse(channel, type, m->sender_id, m->seq, refusal_t::REASON_NOT_FINITE, "mass",
           "payload mass and com must be finite");
    return;
  }
  if (m->mass < 0.0) {
    refuse(channel, type, m->sender_id, m->seq, refusal_t::REASON_OUT_OF_RANGE, "mass",
           fmt::format("payload mass {} kg is negative", m->mass));
    return;
  }
  payload_sender_ = m->sender_id;
  payload_seq_ = m->seq;
  ++counters_.payloads_received;
  if (m->mass == payload_mass_ && com == payload_com_) return;  // a re-send
  truth_ = truth_model(robot_.model, m->mass, com);
  payload_mass_ = m->mass;
  payload_com_ = com;
  switch_->update_robot_model(truth_);
  robot_changed_ = true;  // V, the envelope and the rest are not carried across the change
  if (options_.log) {
    fmt::print(stderr, "{}: plant payload {} kg at ({}, {}, {}) m on '{}' (truth for {})\n",
               options_.node_name, m->mass, com.x(), com.y(), com.z(), m->body, ch_estimate_);
  }
}

void ControllerNode::publish_estimate() {
  const ControlLaw* law = switch_->active();
  if (law == nullptr) return;
  const std::optional<ParameterEstimate> e = law->parameter_estimate();
  if (!e) return;
  const ParameterEstimate against = estimate_against(*e, law->parameter_truth(truth_));
  fill_parameter_estimate(wire_->estimate, stamp(), session_, ++estimate_seq_, law->name(),
                          state_seq_, plant_session_, against, payload_mass_);
  lcm_.publish(ch_estimate_, &wire_->estimate);
  ++counters_.estimates_sent;
}

void ControllerNode::check_stall() {
  const ControlLaw* law = switch_->active();
  const planner::ObjectiveData* e = law != nullptr ? law->objective_evaluation() : nullptr;
  if (e == nullptr) return;
  const auto event = stall_.update(state_.time, state_.qd, *e);
  if (!event) {
    if (stall_.reported() && options_.stall_resend_period > 0.0 &&
        state_.time - last_stall_send_time_ >= options_.stall_resend_period - 1e-9) {
      lcm_.publish(ch_stall_, &wire_->stall);  // same bytes, same seq: receivers dedupe
      last_stall_send_time_ = state_.time;
      ++counters_.stall_resends;
    }
    return;
  }
  auto& m = wire_->stall;
  const int n = robot_.model.dof();
  m.utime = state_utime_;
  m.sender_id = session_;
  m.seq = ++stall_seq_;
  m.reason_code = static_cast<std::int32_t>(event->reason);
  m.reason = event->text;
  m.law_name = law->name();
  m.objective_id = objectives_->id();
  m.objective_version = objectives_->version();
  m.state_seq = state_seq_;
  m.num_joints = n;
  m.q.assign(state_.q.data(), state_.q.data() + n);
  m.qd.assign(state_.qd.data(), state_.qd.data() + n);
  m.objective_value = event->objective_value;
  m.gradient_norm = event->gradient_norm;
  m.task_gradient_norm = event->task_gradient_norm;
  m.velocity_norm = event->velocity_norm;
  m.jacobian_sigma_min = event->sigma_min;
  m.goal_error = event->goal_error;
  m.dwell_time = event->dwell;
  lcm_.publish(ch_stall_, &m);
  last_stall_send_time_ = state_.time;
  ++counters_.stalls_reported;
  if (options_.log)
    fmt::print(stderr, "{}: stall at t = {:.3f} s: {}\n", options_.node_name,
               static_cast<double>(state_sim_utime_) * 1e-6, event->text);
}

void ControllerNode::on_reference(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const char* type = "reference_trajectory_t";
  const int size = static_cast<int>(rbuf->data_size);
  if (auto bad =
          wire::reference_counts_problem(rbuf->data, size, reference_trajectory_t::getHash())) {
    refuse(channel, type, 0, -1, refusal_t::REASON_DECODE_FAILED, "", *bad);
    return;
  }
  // A re-send of the trajectory in force (same sender and id, version not higher) is ignored
  // before decode, as after it below: a multi-megabyte trajectory re-sent every resend period
  // would otherwise cost a full decode each time (~40 ms for 20,000 knots of the Panda). So is
  // a re-send of the version waiting on the decoding thread.
  const auto key = wire::reference_key(rbuf->data, size);
  if (key && key->sender_id > 0 && key->trajectory_id > 0) {
    const Wire& w = *wire_;
    if (not_newer(*key, {w.traj_sender, w.traj_id, w.traj_version})) return;
    if (pending_key_ && not_newer(*key, *pending_key_)) return;
  }
  // Large ones go to the decoding thread; so does any reference while one is there, so that
  // references take effect in the order they arrived.
  if (decoder_ &&
      (rbuf->data_size > options_.async_reference_bytes || decoder_->outstanding() > 0)) {
    const auto* bytes = static_cast<const std::uint8_t*>(rbuf->data);
    ReferenceDecoder::Job job{channel, {bytes, bytes + size}, reference_generation_};
    if (!decoder_->submit(std::move(job))) {
      ++counters_.references_busy;
      refuse(channel, type, key ? key->sender_id : 0, -1, refusal_t::REASON_NOT_ALLOWED, "",
             fmt::format("{} references are already waiting to be decoded; this one is dropped "
                         "(a re-send brings it again)",
                         decoder_->capacity()));
      return;
    }
    if (key) pending_key_ = key;
    return;
  }
  apply_reference(channel, prepare_reference(rbuf->data, size, robot_.model.name, joint_names_),
                  false);
}

void ControllerNode::apply_reference(const std::string& channel, ReferenceResult result,
                                     bool superseded) {
  if (const auto* no = std::get_if<ReferenceRefusal>(&result)) {
    refuse(channel, "reference_trajectory_t", no->sender_id, no->seq, no->reason, no->field,
           no->text);
    return;
  }
  if (superseded) return;
  auto& p = std::get<PreparedReference>(result);
  Wire& w = *wire_;
  if (not_newer({p.sender_id, p.trajectory_id, p.version},
                {w.traj_sender, w.traj_id, w.traj_version})) {
    return;  // a re-send
  }
  w.traj_sender = p.sender_id;
  w.traj_id = p.trajectory_id;
  w.traj_version = p.version;
  w.traj_start_utime = p.start_utime;
  w.traj_speed_bound = p.speed_bound;
  w.interpolation = p.interpolation;
  w.knots = std::move(p.knots);
  w.traj_stepped = false;
  if (w.interpolation == Interpolation::kHold) {
    for (const Knot& k : w.knots) w.traj_stepped = w.traj_stepped || k.q != w.knots.front().q;
  }
  w.traj_changed = true;
}

void ControllerNode::collect_references() {
  if (!decoder_) return;
  while (auto done = decoder_->take()) {
    ++counters_.references_decoded_aside;
    apply_reference(done->channel, std::move(done->result),
                    done->generation != reference_generation_);
  }
  if (decoder_->outstanding() == 0) pending_key_.reset();
}

// ---------------------------------------------------------------------------------------------
// Selection

void ControllerNode::on_select(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const char* type = "controller_select_t";
  const int size = static_cast<int>(rbuf->data_size);
  if (auto bad = wire::select_counts_problem(rbuf->data, size, controller_select_t::getHash())) {
    refuse(channel, type, 0, -1, refusal_t::REASON_DECODE_FAILED, "", *bad);
    return;
  }
  std::string why;
  const auto m = messages::decode<controller_select_t>(rbuf->data, size, &why);
  if (!m) {
    refuse(channel, type, 0, -1, refusal_t::REASON_DECODE_FAILED, "", why);
    return;
  }
  if (options_.auth_key) {
    const messages::AuthResult a = messages::verify(*m, *options_.auth_key, channel);
    if (a != messages::AuthResult::kOk) {
      ++counters_.selects_unauthenticated;
      refuse(channel, type, m->sender_id, m->seq, refusal_t::REASON_UNAUTHENTICATED, "mac",
             messages::describe(a));
      return;
    }
  }
  if (m->sender_id <= 0 || m->request_id <= 0) {
    refuse(channel, type, m->sender_id, m->seq, refusal_t::REASON_OUT_OF_RANGE, "request_id",
           "sender_id and request_id must be > 0");
    return;
  }
  if (!select_seqs_.is_newer(m->sender_id, m->seq)) {
    ++counters_.selects_replayed;
    refuse(channel, type, m->sender_id, m->seq, refusal_t::REASON_STALE, "seq",
           fmt::format("seq {} is not above {}, the newest from this sender (a duplicate or a "
                       "replay; each selection needs a new seq)",
                       m->seq, select_seqs_.find(m->sender_id)->seq));
    return;
  }
  select_seqs_.record(m->sender_id, m->seq);
  if (m->action < controller_select_t::ACTION_SELECT ||
      m->action > controller_select_t::ACTION_UPDATE_PARAMS) {
    refuse(channel, type, m->sender_id, m->seq, refusal_t::REASON_UNKNOWN_CODE, "action",
           fmt::format("unknown action {}", m->action));
    return;
  }
  if (!m->extra_config.empty()) {
    refuse(channel, type, m->sender_id, m->seq, refusal_t::REASON_NOT_ALLOWED, "extra_config",
           "no law of this controller takes extra configuration");
    return;
  }
  ParameterValues values;
  for (int i = 0; i < m->num_params; ++i) {
    values[m->param_names[static_cast<std::size_t>(i)]].push_back(
        m->param_values[static_cast<std::size_t>(i)]);
  }
  if (m->apply_at_utime < 0) {
    refuse(channel, type, m->sender_id, m->seq, refusal_t::REASON_OUT_OF_RANGE, "apply_at_utime",
           "must be >= 0 (0 = at the next state)");
    return;
  }
  const bool later = m->apply_at_utime > 0 && (!have_state_ || m->apply_at_utime > state_utime_);
  if (!have_state_ || later) {
    // Held until its time (a law is activated from a state, so a request before the first state
    // waits for it too).
    if (bus_scheduled() >= kMaxScheduled) {
      refuse(channel, type, m->sender_id, m->seq, refusal_t::REASON_NOT_ALLOWED, "apply_at_utime",
             fmt::format("{} scheduled requests are already waiting (the limit)", kMaxScheduled));
      last_request_id_ = m->request_id;
      last_request_sender_ = m->sender_id;
      last_request_result_ = controller_status_t::RESULT_REFUSED;
      publish_status();
      return;
    }
    Timed t;
    t.apply_utime = m->apply_at_utime;
    t.from_bus = true;
    t.sender = m->sender_id;
    t.request_id = m->request_id;
    t.action = m->action;
    t.law = m->law_name;
    t.values = values;
    t.origin = fmt::format("request {} of sender {}", m->request_id, m->sender_id);
    schedule(std::move(t));
    if (later) {
      last_request_id_ = m->request_id;
      last_request_sender_ = m->sender_id;
      last_request_result_ = controller_status_t::RESULT_SCHEDULED;
      publish_status();
    }
    return;
  }
  handle_select(m->sender_id, m->request_id, m->action, m->law_name, values);
}

void ControllerNode::schedule(Timed t) {
  // upper_bound: equal times keep their arrival order.
  const auto at =
      std::upper_bound(timed_.begin(), timed_.end(), t.apply_utime,
                       [](std::int64_t u, const Timed& x) { return u < x.apply_utime; });
  timed_.insert(at, std::move(t));
}

int ControllerNode::bus_scheduled() const {
  return static_cast<int>(
      std::count_if(timed_.begin(), timed_.end(), [](const Timed& t) { return t.from_bus; }));
}

void ControllerNode::apply_due(std::int64_t utime, std::int64_t sim_utime) {
  // Scenario events are due by sim time, requests by state time: the same clock in lockstep
  // (sim_utime == utime, so the due ones are a prefix of timed_), different ones in realtime
  // (wall time there), so the earliest due entry in (apply_utime, arrival) order goes first.
  const auto due = [&](const Timed& t) {
    return t.apply_utime <= (t.sim_clock ? sim_utime : utime);
  };
  for (auto it = std::find_if(timed_.begin(), timed_.end(), due); it != timed_.end();
       it = std::find_if(timed_.begin(), timed_.end(), due)) {
    Timed t = std::move(*it);
    timed_.erase(it);
    const double at = static_cast<double>(sim_utime) * 1e-6;  // since the plant started
    if (t.set_point) {
      hold_set_point(t.q);
      if (options_.log)
        fmt::print(stderr, "{}: {}: new set point at t = {} s\n", options_.node_name, t.origin, at);
      continue;
    }
    if (t.objective) {
      objectives_->set(t.objective, session_);
      ++counters_.objectives_accepted;
      objective_changed_ = true;
      stall_.reset();
      if (options_.log)
        fmt::print(stderr, "{}: {}: objective {} at t = {} s\n", options_.node_name, t.origin,
                   t.objective->id, at);
      publish_status();
      continue;
    }
    handle_select(t.sender, t.request_id, t.action, t.law, t.values);
  }
}

void ControllerNode::hold_set_point(const Eigen::VectorXd& q) {
  set_point_ = q;
  ++reference_generation_;  // a reference still on the decoding thread arrived before this
  Wire& w = *wire_;
  w.knots.clear();
  w.traj_sender = 0;
  w.traj_id = 0;
  w.traj_version = -1;
  w.traj_stepped = false;
  w.traj_changed = true;
}

void ControllerNode::handle_select(std::int64_t sender, std::int64_t request_id, int action,
                                   const std::string& law, const ParameterValues& values) {
  const Reference ref = reference_at(state_utime_);
  int result = controller_status_t::RESULT_REFUSED;
  switch (action) {
    case controller_select_t::ACTION_SELECT: {
      const SwitchResult r = switch_->request(law, values, state_, ref);
      result = r.accepted ? int{controller_status_t::RESULT_ACCEPTED}
                          : int{controller_status_t::RESULT_REFUSED};
      break;
    }
    case controller_select_t::ACTION_VALIDATE_ONLY: {
      const SwitchResult r = switch_->validate(law, values, state_, ref);
      result = r.accepted ? int{controller_status_t::RESULT_VALIDATED}
                          : int{controller_status_t::RESULT_REFUSED};
      break;
    }
    case controller_select_t::ACTION_DEACTIVATE:
      switch_->deactivate();
      result = controller_status_t::RESULT_ACCEPTED;
      break;
    case controller_select_t::ACTION_UPDATE_PARAMS: {
      if (law != switch_->active_name()) {
        switch_->note_refusal(
            fmt::format("update of parameters for law '{}' refused: the active law is '{}'", law,
                        switch_->active_name().empty() ? "none" : switch_->active_name()));
        result = controller_status_t::RESULT_REFUSED;
      } else {
        const SwitchResult r = switch_->request(law, values, state_, ref);
        result = r.accepted ? int{controller_status_t::RESULT_ACCEPTED}
                            : int{controller_status_t::RESULT_REFUSED};
      }
      break;
    }
    default:
      break;
  }
  if (sender != 0) {  // the initial --law is not a request
    last_request_id_ = request_id;
    last_request_sender_ = sender;
    last_request_result_ = result;
    ++counters_.selects_answered;
  }
  if (options_.log && result == controller_status_t::RESULT_REFUSED) {
    fmt::print(stderr, "{}: selection {} refused: {}\n", options_.node_name, request_id,
               switch_->last_refusal_reason());
  }
  publish_status();
}

// ---------------------------------------------------------------------------------------------
// The cycle

void ControllerNode::on_state(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const double t0 = wall();
  const char* type = "arm_state_t";
  const int size = static_cast<int>(rbuf->data_size);
  if (auto bad = wire::state_counts_problem(rbuf->data, size, arm_state_t::getHash())) {
    refuse(channel, type, 0, -1, refusal_t::REASON_DECODE_FAILED, "", *bad);
    return;
  }
  std::string why;
  const auto s = messages::decode<arm_state_t>(rbuf->data, size, &why);
  if (!s) {
    refuse(channel, type, 0, -1, refusal_t::REASON_DECODE_FAILED, "", why);
    return;
  }
  const int n = robot_.model.dof();
  if (s->num_joints != n) {
    refuse(channel, type, s->sender_id, s->seq, refusal_t::REASON_SIZE_MISMATCH, "num_joints",
           fmt::format("{} joints, but robot '{}' has {}", s->num_joints, robot_.model.name, n));
    return;
  }
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!std::isfinite(s->q[k]) || !std::isfinite(s->qd[k])) {
      refuse(channel, type, s->sender_id, s->seq, refusal_t::REASON_NOT_FINITE,
             fmt::format("{}[{}]", std::isfinite(s->q[k]) ? "qd" : "q", i), "not finite");
      return;
    }
  }
  // Which states are taken (messages::LiveSequence): a new plant session at once (another
  // sender_id, or a new session_nonce: a plant restarted with its fixed id), a state above the
  // newest, but a seq far ahead of a live session only once a follow-up confirms it, and the
  // genuine session again when a forged jump was taken and then fell silent.
  const messages::SeqVerdict verdict =
      state_stream_.offer(s->sender_id, s->seq, wall(), s->session_nonce);
  switch (verdict) {
    case messages::SeqVerdict::kRepeat:
      // Lockstep re-send of a state already answered: the cached command, unchanged.
      if (!wire_->command_bytes.empty()) {
        lcm_.publish(ch_command_, wire_->command_bytes.data(),
                     static_cast<unsigned int>(wire_->command_bytes.size()));
        ++counters_.commands_sent;
        ++counters_.command_resends;
      }
      return;
    case messages::SeqVerdict::kOlder:
      refuse(channel, type, s->sender_id, s->seq, refusal_t::REASON_STALE, "seq",
             fmt::format("seq {} is older than the newest state {}", s->seq, state_seq_));
      return;
    case messages::SeqVerdict::kSuspectJump:
      ++counters_.state_jumps_refused;
      refuse(channel, type, s->sender_id, s->seq, refusal_t::REASON_OUT_OF_RANGE, "seq",
             fmt::format("seq {} jumps more than {} ahead of the newest state {} of a live plant "
                         "session; taken only if the next state follows it (a forged state?)",
                         s->seq, options_.max_state_jump, state_seq_));
      return;
    case messages::SeqVerdict::kResync:
      ++counters_.state_resyncs;
      if (options_.log)
        fmt::print(stderr,
                   "{}: states of plant session {} resumed below the newest seq {} (seq {}), "
                   "after {} s without a newer one: following them again\n",
                   options_.node_name, s->sender_id, state_seq_, s->seq, options_.state_timeout);
      break;
    case messages::SeqVerdict::kFirst:
    case messages::SeqVerdict::kNext:
    case messages::SeqVerdict::kConfirmedJump:
      break;
  }
  // A re-sync restarts the sequence like a new plant (no difference across it).
  const bool new_plant =
      verdict == messages::SeqVerdict::kFirst || verdict == messages::SeqVerdict::kResync;
  if (verdict == messages::SeqVerdict::kNext) {  // (wire seqs: their difference in uint64)
    counters_.states_missed += static_cast<std::int64_t>(
        static_cast<std::uint64_t>(s->seq) - static_cast<std::uint64_t>(state_seq_) - 1);
  }

  state_.time = static_cast<double>(s->utime) * 1e-6;
  state_.q = Eigen::Map<const Eigen::VectorXd>(s->q.data(), n);
  state_.qd = Eigen::Map<const Eigen::VectorXd>(s->qd.data(), n);
  state_utime_ = s->utime;
  state_sim_utime_ = s->sim_utime;
  state_seq_ = s->seq;
  plant_session_ = s->sender_id;
  plant_nonce_ = s->session_nonce;
  state_flags_ = s->arm_flags;
  joint_flags_ = s->joint_flags;
  last_state_wall_ = wall();
  const bool resumed = stale_;
  if (stale_) {
    stale_ = false;
    if (options_.log)
      fmt::print(stderr, "{}: states resumed (seq {}); commanding again\n", options_.node_name,
                 s->seq);
  }
  const bool first_state = !have_state_;
  if (!have_state_) {
    have_state_ = true;
    if (set_point_.size() == 0) set_point_ = state_.q;  // hold where the arm is
    last_status_utime_ = s->utime;
  }
  collect_references();  // the references decoded aside since the last state, in order
  apply_due(state_utime_, s->sim_utime);  // set points first change this cycle's reference
  const Reference ref = reference_at(state_utime_);
  if (resumed && switch_->has_active()) switch_->reactivate(state_, ref);

  ++counters_.cycles;
  bool armed = false;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
  if (switch_->has_active() || switch_->has_pending()) {
    try {
      tau = switch_->compute(state_, ref);
      armed = tau.allFinite();
      if (!armed) {
        ++counters_.law_faults;
        faulted_ = true;
        tau.setZero();
      } else {
        faulted_ = false;
      }
    } catch (const std::exception& e) {
      ++counters_.law_faults;
      if (!faulted_ && options_.log)
        fmt::print(stderr, "{}: law failed: {}\n", options_.node_name, e.what());
      faulted_ = true;
      tau.setZero();
    }
  }
  publish_command(armed, tau);
  const bool swapped = switch_->swapped_last_cycle();
  if (swapped || new_plant || resumed) stall_.reset();
  if (armed) check_stall();
  // LYAPUNOV on every `lyapunov_every`-th cycle (V' is then differenced over that many cycles);
  // a swap, a new plant or resumed states between two reports still break the difference.
  lyapunov_break_ = lyapunov_break_ || swapped || new_plant || resumed || !armed ||
                    objective_changed_ || wire_->traj_changed || robot_changed_;
  robot_changed_ = false;
  if (armed && (counters_.cycles - 1) % options_.lyapunov_every == 0) {
    publish_lyapunov(ref, lyapunov_break_);
    lyapunov_break_ = false;
  }
  wire_->traj_changed = false;
  objective_changed_ = false;

  const double dtc = wall() - t0;
  cycle_time_sum_ += dtc;
  cycle_time_max_ = std::max(cycle_time_max_, dtc);
  ++cycle_time_count_;
  // At once after a lifecycle change (and at the first state: what runs), else at the period
  // of state time in lockstep (realtime: poll() on wall time).
  const bool period_due =
      options_.clock == ControllerClock::kLockstep &&
      static_cast<double>(s->utime - last_status_utime_) * 1e-6 >= options_.status_period - 1e-9;
  if (swapped || first_state || period_due) publish_status();
}

void ControllerNode::publish_command(bool armed, const Eigen::VectorXd& tau) {
  auto& c = wire_->command;
  c.utime = options_.clock == ControllerClock::kLockstep ? state_utime_ : stamp();
  c.sender_id = session_;
  c.seq = ++command_seq_;
  c.state_seq = state_seq_;
  c.state_sender_id = plant_session_;
  c.state_nonce = plant_nonce_;
  c.armed = armed ? 1 : 0;
  c.mode = arm_msgs::arm_command_t::MODE_TORQUE;
  c.controller_name = options_.node_name;
  c.law_name = armed ? switch_->active_name() : "";
  c.num_joints = static_cast<std::int32_t>(tau.size());
  c.value.assign(tau.data(), tau.data() + tau.size());
  if (options_.auth_key) {
    messages::sign(c, *options_.auth_key, ch_command_);
  } else {
    c.mac_length = 0;
    c.mac.clear();
  }
  const int size = c.getEncodedSize();
  wire_->command_bytes.resize(static_cast<std::size_t>(size));
  c.encode(wire_->command_bytes.data(), 0, size);
  lcm_.publish(ch_command_, wire_->command_bytes.data(), static_cast<unsigned int>(size));
  ++counters_.commands_sent;
}

void ControllerNode::publish_lyapunov(const Reference& reference, bool discontinuous) {
  ControlLaw* law = switch_->active();
  if (law == nullptr) return;
  auto& m = wire_->lyapunov;
  LyapunovReport v;
  try {
    v = law->lyapunov(state_, reference);
  } catch (const std::exception& e) {
    v.certified = false;
    v.reason = std::string("lyapunov() failed: ") + e.what();
  }
  m.utime = state_utime_;
  m.sender_id = session_;
  m.seq = ++lyapunov_seq_;
  m.law_name = law->name();
  m.citation = v.equation;
  m.state_seq = state_seq_;
  m.objective_id = objectives_->id();
  m.trajectory_id = wire_->traj_id;
  m.v_unit = v.unit;
  m.v = std::isfinite(v.value) ? v.value : kNaN;
  // V' along the measured motion and the certificate test (LyapunovMonitor: measured slope against
  // the trapezoid mean of the predicted V', with its tolerance and persistence). Not differenced
  // across a swap, a reset, a new plant session or a change of reference.
  if (discontinuous || wire_->traj_changed || objective_changed_ ||
      (state_flags_ & arm_state_t::ARM_FLAG_RESET) != 0) {
    monitor_.reset();
    rest_.reset();
    envelope_due_ = true;
  }
  const LyapunovVerdict verdict =
      monitor_.update({static_cast<double>(state_sim_utime_) * 1e-6, m.v, v.derivative, v.certified,
                       v.half_step_rate});
  m.vdot_measured = verdict.vdot_measured;
  m.vdot_predicted = v.derivative && std::isfinite(*v.derivative) ? *v.derivative : kNaN;
  m.vdot_tolerance = verdict.checked ? verdict.tolerance : kNaN;
  const Eigen::VectorXd eq = state_.q - reference.q;
  const Eigen::VectorXd eqd = reference.qd.size() == state_.qd.size()
                                  ? Eigen::VectorXd(state_.qd - reference.qd)
                                  : state_.qd;
  m.error_norm = v.error_norm ? *v.error_norm : std::sqrt(eq.squaredNorm() + eqd.squaredNorm());
  // q_d as the law got it; none while a task-encoding law follows an objective (it ignores q_d).
  const bool joint_reference = law->objective_evaluation() == nullptr;
  m.num_joints = joint_reference ? static_cast<std::int32_t>(reference.q.size()) : 0;
  m.q_desired.assign(reference.q.data(), reference.q.data() + m.num_joints);
  if (reference.qd.size() == reference.q.size()) {
    m.qd_desired.assign(reference.qd.data(), reference.qd.data() + m.num_joints);
  } else {
    m.qd_desired.assign(static_cast<std::size_t>(m.num_joints), 0.0);  // empty qd means zero
  }
  // The law's envelope, computed once per segment (from a swap, a new reference, a reset, a new
  // robot model) with |e| at the segment's first report as |e(0)|.
  if (envelope_due_) {
    envelope_due_ = false;
    envelope_start_utime_ = state_utime_;
    EnvelopeRequest request;
    request.e0_norm = m.error_norm;
    request.reference_speed_bound = wire_->knots.empty() ? 0.0 : wire_->traj_speed_bound;
    request.disturbance_bound = options_.disturbance_bound;
    request.domain_radius = options_.envelope_domain;
    envelope_ = law->envelope(request);
  }
  const bool enveloped = envelope_ && envelope_->valid;
  const double since = static_cast<double>(state_utime_ - envelope_start_utime_) * 1e-6;
  m.error_bound = enveloped ? envelope_->at(since) : kNaN;
  m.decay_rate = enveloped ? envelope_->decay_rate : kNaN;
  m.ultimate_bound = enveloped ? envelope_->ultimate : kNaN;
  // The judgement (certificate.hpp): the plant's flags, a stepped reference, the monitor, the
  // envelope and a rest away from a set point, in that order.
  CertificateInputs in;
  in.report = v;
  in.verdict = verdict;
  in.envelope = envelope_;
  in.envelope_time = since;
  in.error_norm = m.error_norm;
  in.plant.joints.resize(joint_flags_.size());
  for (std::size_t j = 0; j < joint_flags_.size(); ++j) {
    const int f = joint_flags_[j];
    in.plant.joints[j] = {(f & arm_state_t::JOINT_FLAG_VOLTAGE_SATURATED) != 0,
                          (f & arm_state_t::JOINT_FLAG_CURRENT_SATURATED) != 0,
                          (f & arm_state_t::JOINT_FLAG_TORQUE_SATURATED) != 0,
                          (f & kLimitFlags) != 0};
  }
  in.plant.watchdog_fallback = (state_flags_ & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK) != 0;
  const bool set_point = (reference.qd.size() == 0 || reference.qd.isZero(0.0)) &&
                         (reference.qdd.size() == 0 || reference.qdd.isZero(0.0));
  in.set_point_law = joint_reference && set_point;
  in.rest = rest_.update(state_.time, state_.qd, eq);
  in.stepped_reference = !wire_->knots.empty() && wire_->traj_stepped;
  const CertificateJudgement judged = judge_certificate(in);
  m.citation = judged.equation;
  m.reason = judged.reason;
  switch (judged.status) {
    case CertificateStatus::kCertified:
      m.status = lyapunov_report_t::CERT_CERTIFIED;
      break;
    case CertificateStatus::kViolated:
      m.status = lyapunov_report_t::CERT_VIOLATED;
      ++counters_.lyapunov_violations;
      break;
    case CertificateStatus::kNoCertificate:
      m.status = lyapunov_report_t::CERT_NO_CERTIFICATE;
      break;
  }
  lcm_.publish(ch_lyapunov_, &m);
  ++counters_.lyapunov_sent;
  if (guard_) guard_report(m);
}

// ---------------------------------------------------------------------------------------------
// The certificate guard

void ControllerNode::guard_report(const lyapunov_report_t& m) {
  const std::int64_t swaps = switch_->num_swaps();
  const bool was_watching = !guard_->tripped();  // until this report
  if (was_watching) {
    if (swaps != guard_swaps_) guard_->restart();  // another law, another certificate
    guard_swaps_ = swaps;
    GuardSample sample;
    sample.time = static_cast<double>(state_sim_utime_) * 1e-6;  // m.utime: wall in realtime
    sample.law = m.law_name;
    sample.status = m.status == lyapunov_report_t::CERT_CERTIFIED ? CertificateStatus::kCertified
                    : m.status == lyapunov_report_t::CERT_VIOLATED
                        ? CertificateStatus::kViolated
                        : CertificateStatus::kNoCertificate;
    sample.reason = m.reason;
    sample.error_norm = m.error_norm;
    sample.error_bound = m.error_bound;
    if (!guard_->update(sample)) return;
    // Tripped: hold the arm where it is (the law in force follows that set point until the
    // guard law takes over at the next cycle boundary); V is not differenced across the change.
    guard_trip_utime_ = state_utime_;
    guard_hold_ = state_.q;
    hold_set_point(guard_hold_);
    monitor_.reset();
    envelope_due_ = true;
    if (options_.log) {
      fmt::print(stderr, "{}: certificate guard tripped: {}; holding q = [{}] with {}\n",
                 options_.node_name, guard_->trip()->text,
                 fmt::join(guard_hold_.data(), guard_hold_.data() + guard_hold_.size(), ", "),
                 options_.guard->law);
    }
  } else if (guard_settled_ || swaps != guard_swaps_) {
    // A law was swapped in after the trip: the guard law, or one an operator selected since
    // (the guard does not override a selection, and never swaps back by itself).
    guard_settled_ = true;
    return;
  } else if (switch_->has_pending()) {
    return;  // the guard's swap waits for the cycle boundary
  }
  const SwitchResult r =
      switch_->request(options_.guard->law, options_.guard->gains, state_,
                       reference_at(state_utime_), options_.guard->max_torque_jump);
  if (!r.accepted && counters_.guard_swap_refusals++ == 0 && options_.log) {
    fmt::print(stderr, "{}: the guard's swap was refused (asked again each report): {}\n",
               options_.node_name, r.reason);
  }
  if (was_watching || r.accepted) publish_status();  // not once per report while refused
}

void ControllerNode::publish_status() {
  auto& st = wire_->status;
  st.utime = stamp();
  st.sender_id = session_;
  st.seq = ++status_seq_;
  st.note.clear();
  if (stale_) {
    st.lifecycle_state = controller_status_t::STATE_STALE;
    st.note = fmt::format(
        "no state for {} s (--state-timeout; last seq {}): not commanding; the plant's watchdog "
        "holds the arm until states resume",
        options_.state_timeout, state_seq_);
  } else if (!switch_->has_active() && !switch_->has_pending()) {
    st.lifecycle_state = controller_status_t::STATE_INACTIVE;
    st.note = "no law selected: states are answered unarmed (select one with CONTROLLER_SELECT)";
  } else if (faulted_) {
    st.lifecycle_state = controller_status_t::STATE_FAULT;
    st.note = "the active law's last output was not finite or it threw: commands go out unarmed";
  } else if (switch_->has_pending()) {
    st.lifecycle_state = controller_status_t::STATE_SWAPPING;
  } else {
    st.lifecycle_state = controller_status_t::STATE_ACTIVE;
  }
  st.active_law = switch_->active_name();
  const bool guard_tripped = guard_ && guard_->tripped();
  st.guard_state = !guard_         ? int{controller_status_t::GUARD_OFF}
                   : guard_tripped ? int{controller_status_t::GUARD_TRIPPED}
                                   : int{controller_status_t::GUARD_WATCHING};
  st.guard_law = guard_ ? options_.guard->law : "";
  st.guard_reason = guard_tripped ? guard_->trip()->text : "";
  st.guard_trip_utime = guard_tripped ? guard_trip_utime_ : 0;
  st.guard_num_joints = guard_tripped ? static_cast<std::int32_t>(guard_hold_.size()) : 0;
  st.guard_hold_q.assign(guard_hold_.data(), guard_hold_.data() + st.guard_num_joints);
  if (guard_tripped && !guard_settled_ && st.note.empty()) {
    st.note = fmt::format(
        "certificate guard tripped; its swap to {} is not done yet{}", options_.guard->law,
        counters_.guard_swap_refusals > 0
            ? " (refused, asked again each report: " + switch_->last_refusal_reason() + ")"
            : "");
  }
  const bool reporting = switch_->active() != nullptr && !stale_ && lyapunov_seq_ >= 0 &&
                         wire_->lyapunov.law_name == st.active_law;
  st.v = reporting ? wire_->lyapunov.v : kNaN;
  st.vdot = reporting ? wire_->lyapunov.vdot_measured : kNaN;
  st.param_names.clear();
  st.param_values.clear();
  if (const ControlLaw* law = switch_->active()) {
    for (const ParameterSpec& spec : law->parameter_specs()) {
      const auto it = law->parameters().all().find(spec.name);
      if (it == law->parameters().all().end()) continue;
      const Eigen::MatrixXd& v = it->second;
      if (spec.shape == ParameterShape::kScalar) {
        st.param_names.push_back(spec.name);
        st.param_values.push_back(v(0, 0));
      } else if (spec.shape == ParameterShape::kPerJoint) {
        for (Eigen::Index j = 0; j < v.size(); ++j) {
          st.param_names.push_back(fmt::format("{}[{}]", spec.name, j));
          st.param_values.push_back(v(j));
        }
      } else {
        for (Eigen::Index i = 0; i < v.rows(); ++i) {
          for (Eigen::Index j = 0; j < v.cols(); ++j) {
            st.param_names.push_back(fmt::format("{}[{},{}]", spec.name, i, j));
            st.param_values.push_back(v(i, j));
          }
        }
      }
    }
  }
  st.num_params = static_cast<std::int32_t>(st.param_names.size());
  st.num_swaps = switch_->num_swaps();
  st.num_refused = switch_->num_refusals();
  st.last_refusal_reason = switch_->last_refusal_reason();
  st.last_request_id = last_request_id_;
  st.last_request_sender_id = last_request_sender_;
  st.last_request_result = last_request_result_;
  st.num_scheduled = static_cast<std::int32_t>(timed_.size());
  st.active_trajectory_id = wire_->traj_id;
  st.active_trajectory_version = wire_->traj_id != 0 ? wire_->traj_version : -1;
  st.active_trajectory_start_utime = wire_->traj_id != 0 ? wire_->traj_start_utime : 0;
  st.active_objective_id = objectives_->id();
  st.active_objective_version = objectives_->version();
  st.num_cycles = counters_.cycles;
  st.num_commands_sent = counters_.commands_sent;
  st.num_states_missed = counters_.states_missed;
  st.num_inputs_refused = counters_.inputs_refused;
  st.last_state_seq = state_seq_;
  st.compute_time_mean =
      cycle_time_count_ > 0 ? cycle_time_sum_ / static_cast<double>(cycle_time_count_) : kNaN;
  st.compute_time_max = cycle_time_count_ > 0 ? cycle_time_max_ : kNaN;
  cycle_time_sum_ = 0.0;
  cycle_time_max_ = 0.0;
  cycle_time_count_ = 0;
  last_status_utime_ = state_utime_;
  last_status_wall_ = wall();
  lcm_.publish(ch_status_, &st);
  ++counters_.statuses_sent;
  if (!stale_ && !faulted_) publish_estimate();  // at the status rate, with the status
}

void ControllerNode::poll() {
  if (options_.clock != ControllerClock::kRealtime) return;
  collect_references();
  const double now = wall();
  if (have_state_ && !stale_ && now - last_state_wall_ > options_.state_timeout) {
    stale_ = true;
    ++counters_.state_timeouts;
    if (options_.log)
      fmt::print(stderr,
                 "{}: no state for {} s (last seq {}); not commanding until states resume\n",
                 options_.node_name, options_.state_timeout, state_seq_);
    publish_status();
  }
  if (now - last_status_wall_ >= options_.status_period) publish_status();
}

int ControllerNode::run() {
  while (!stop_.load(std::memory_order_relaxed)) {
    const int r = lcm_.handleTimeout(static_cast<int>(kMaxWaitSlice * 1000));
    if (r < 0) {
      if (stop_.load()) break;
      fmt::print(stderr, "{}: error: LCM handle failed; check --lcm-url\n", options_.node_name);
      return 3;
    }
    poll();
  }
  return 0;
}

}  // namespace arm::controller
