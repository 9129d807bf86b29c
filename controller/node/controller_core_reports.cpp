// The controller core's outputs: the command, the LYAPUNOV report and the certificate guard that
// reads it, the status, the parameter estimate and the stall event.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <limits>

#include "arm/messages/message_auth.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "controller_core.hpp"
#include "objective_input.hpp"

namespace arm::controller {

namespace {

using arm_msgs::arm_state_t;
using arm_msgs::controller_status_t;
using arm_msgs::lyapunov_report_t;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

void ControllerCore::publish_command(bool armed, const Eigen::VectorXd& tau) {
  auto& c = command_msg_;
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
    messages::sign(c, *options_.auth_key, channels_.command);
  } else {
    c.mac_length = 0;
    c.mac.clear();
  }
  out_.command(c);
  ++counters_.commands_sent;
}

void ControllerCore::publish_lyapunov(const Reference& reference, bool discontinuous) {
  ControlLaw* law = switch_->active();
  if (law == nullptr) return;
  auto& m = lyapunov_msg_;
  m.utime = state_utime_;
  m.sender_id = session_;
  m.seq = ++lyapunov_seq_;
  m.state_seq = state_seq_;
  m.objective_id = objectives_->id();
  m.trajectory_id = reference_.trajectory_id();
  LyapunovReportInputs sample;
  sample.sim_time = static_cast<double>(state_sim_utime_) * 1e-6;
  sample.utime = state_utime_;
  sample.restart = discontinuous || reference_.changed() || objective_changed_ ||
                   (state_flags_ & arm_state_t::ARM_FLAG_RESET) != 0;
  sample.plant = plant_flags(state_flags_, joint_flags_);
  sample.stepped_reference = reference_.stepped();
  sample.reference_speed_bound = reference_.speed_bound();
  if (reporter_.report(*law, state_, reference, sample, m) == CertificateStatus::kViolated) {
    ++counters_.lyapunov_violations;
  }
  out_.lyapunov(m);
  ++counters_.lyapunov_sent;
  if (guard_) guard_report(m);
}

// ---------------------------------------------------------------------------------------------
// The certificate guard

void ControllerCore::guard_report(const lyapunov_report_t& m) {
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
    reporter_.restart_segment();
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

void ControllerCore::publish_status() {
  auto& st = status_msg_;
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
                         lyapunov_msg_.law_name == st.active_law;
  st.v = reporting ? lyapunov_msg_.v : kNaN;
  st.vdot = reporting ? lyapunov_msg_.vdot_measured : kNaN;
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
  st.num_scheduled = schedule_.size();
  const std::int64_t trajectory = reference_.trajectory_id();
  st.active_trajectory_id = trajectory;
  st.active_trajectory_version = trajectory != 0 ? reference_.version() : -1;
  st.active_trajectory_start_utime = trajectory != 0 ? reference_.start_utime() : 0;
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
  out_.status(st);
  ++counters_.statuses_sent;
  if (!stale_ && !faulted_) publish_estimate();  // at the status rate, with the status
}

void ControllerCore::publish_estimate() {
  const ControlLaw* law = switch_->active();
  if (law == nullptr) return;
  const std::optional<ParameterEstimate> e = law->parameter_estimate();
  if (!e) return;
  const ParameterEstimate against = estimate_against(*e, law->parameter_truth(truth_));
  fill_parameter_estimate(estimate_msg_, stamp(), session_, ++estimate_seq_, law->name(),
                          state_seq_, plant_session_, against, payload_mass_);
  out_.estimate(estimate_msg_);
  ++counters_.estimates_sent;
}

void ControllerCore::check_stall() {
  const ControlLaw* law = switch_->active();
  const task::ObjectiveData* e = law != nullptr ? law->objective_evaluation() : nullptr;
  if (e == nullptr) return;
  const auto event = stall_.update(state_.time, state_.qd, *e);
  if (!event) {
    if (stall_.reported() && options_.stall_resend_period > 0.0 &&
        state_.time - last_stall_send_time_ >= options_.stall_resend_period - 1e-9) {
      out_.stall(stall_msg_);  // same message, same seq: receivers dedupe
      last_stall_send_time_ = state_.time;
      ++counters_.stall_resends;
    }
    return;
  }
  auto& m = stall_msg_;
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
  out_.stall(m);
  last_stall_send_time_ = state_.time;
  ++counters_.stalls_reported;
  if (options_.log)
    fmt::print(stderr, "{}: stall at t = {:.3f} s: {}\n", options_.node_name,
               static_cast<double>(state_sim_utime_) * 1e-6, event->text);
}

}  // namespace arm::controller
