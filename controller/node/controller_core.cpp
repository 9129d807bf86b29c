#include "controller_core.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <utility>

#include "arm/controller/registry.hpp"
#include "arm/messages/node_support.hpp"
#include "arm/messages/refusal_fill.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "objective_input.hpp"
#include "reference_decoder.hpp"

namespace arm::controller {

namespace {

using arm_msgs::arm_state_t;
using arm_msgs::refusal_t;

constexpr int kRefusalsLogged = 5;
// References on the decoding thread at most (waiting or in progress): a sender publishing new
// multi-megabyte versions faster than they decode gets refusals, not an unbounded queue.
constexpr std::size_t kReferencesWaiting = 4;

ControllerClocks with_defaults(ControllerClocks c) {
  if (!c.steady) c.steady = [] { return messages::steady_seconds(); };
  if (!c.utime) {
    c.utime = [] {
      return std::chrono::duration_cast<std::chrono::microseconds>(
                 std::chrono::system_clock::now().time_since_epoch())
          .count();
    };
  }
  return c;
}

}  // namespace

ControllerChannels::ControllerChannels(const std::string& prefix)
    : state(prefix + "/ARM_STATE"),
      command(prefix + "/ARM_COMMAND"),
      select(prefix + "/CONTROLLER_SELECT"),
      reference(prefix + "/ARM_REFERENCE"),
      status(prefix + "/CONTROLLER_STATUS"),
      lyapunov(prefix + "/LYAPUNOV"),
      refusal(prefix + "/REFUSAL"),
      objective(prefix + "/ARM_OBJECTIVE"),
      stall(prefix + "/ARM_STALL"),
      payload(prefix + "/PLANT_PAYLOAD"),
      estimate(prefix + "/PARAMETER_ESTIMATE") {}

ControllerCore::ControllerCore(const model::RobotDescription& robot,
                               const ControllerNodeOptions& options, ControllerPublisher& out,
                               ControllerClocks clocks)
    : options_(options),
      robot_(robot),
      out_(out),
      clocks_(with_defaults(std::move(clocks))),
      reference_(robot_.model.dof()),
      reporter_(options.lyapunov_monitor, options.rest, options.disturbance_bound,
                options.envelope_domain),
      objectives_(std::make_unique<ObjectiveInput>(robot_.model)),
      stall_(options.stall) {
  const int n = robot_.model.dof();
  if (options_.prefix.empty()) options_.prefix = robot_.model.name;
  check_controller_options(options_, robot_.model);
  channels_ = ControllerChannels(options_.prefix);
  state_stream_ = messages::LiveSequence(
      {.max_jump = options_.max_state_jump, .timeout = options_.state_timeout});
  if (!options_.set_point.empty()) {
    reference_.set_point(Eigen::Map<const Eigen::VectorXd>(options_.set_point.data(), n));
  }

  ControlContext context;
  context.model = controller_belief(robot_.model, options_.model_error);  // throws on bad values
  context.robot_model = robot_.model;
  truth_ = robot_.model;
  context.dt = options_.dt;
  switch_ = std::make_unique<LawSwitch>(registry_of(options_), context, options_.max_torque_jump);
  if (options_.guard) {
    if (auto bad =
            certificate_guard_problem(*options_.guard, context, "--guard", registry_of(options_))) {
      throw std::invalid_argument(*bad);
    }
    guard_.emplace(*options_.guard);
  }
  session_ = options_.sender_id > 0 ? options_.sender_id : messages::random_session_id();
  for (TimedRequest& t : initial_requests(options_, context, robot_.model, session_)) {
    schedule_.add(std::move(t));
  }

  start_wall_ = clocks_.steady();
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
}

ControllerCore::~ControllerCore() = default;

double ControllerCore::wall() const { return clocks_.steady() - start_wall_; }

std::int64_t ControllerCore::stamp() const {
  if (options_.clock == ControllerClock::kLockstep) return state_utime_;
  return clocks_.utime();
}

void ControllerCore::refuse(const std::string& channel, const char* type, std::int64_t sender,
                            std::int64_t seq, int reason, const std::string& field,
                            const std::string& text) {
  ++counters_.inputs_refused;
  messages::fill_refusal(
      refusal_msg_, stamp(), session_, ++refusal_seq_, options_.node_name, counters_.inputs_refused,
      {channel, type, sender, seq, reason, field, text}, options_.log ? kRefusalsLogged : 0);
  out_.refusal(refusal_msg_);
}

// ---------------------------------------------------------------------------------------------
// The cycle

void ControllerCore::on_state(const arm_state_t& state, const std::string& channel,
                              double received) {
  const double t0 = received;
  const char* type = "arm_state_t";
  const arm_state_t* s = &state;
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
      if (command_seq_ >= 0) {
        out_.command_again();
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
    if (!reference_.has_set_point()) reference_.set_point(state_.q);  // hold where the arm is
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
                    objective_changed_ || reference_.changed() || robot_changed_;
  robot_changed_ = false;
  if (armed && (counters_.cycles - 1) % options_.lyapunov_every == 0) {
    publish_lyapunov(ref, lyapunov_break_);
    lyapunov_break_ = false;
  }
  reference_.clear_changed();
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

void ControllerCore::poll() {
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

}  // namespace arm::controller
