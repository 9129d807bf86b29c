// The controller core's inputs other than the state: selections (now or timed), references,
// objectives and the plant's payload.
#include <fmt/format.h>

#include <cmath>
#include <utility>
#include <variant>

#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "controller_core.hpp"
#include "objective_input.hpp"
#include "reference_decoder.hpp"

namespace arm::controller {

namespace {

using arm_msgs::controller_select_t;
using arm_msgs::controller_status_t;
using arm_msgs::reference_trajectory_t;
using arm_msgs::refusal_t;

constexpr int kMaxScheduled = 64;  // scheduled bus requests held at once (a bound on memory)

}  // namespace

// ---------------------------------------------------------------------------------------------
// Selection

void ControllerCore::on_select(const controller_select_t& m, const std::string& channel) {
  const char* type = "controller_select_t";
  if (options_.auth_key) {
    const messages::AuthResult a = messages::verify(m, *options_.auth_key, channel);
    if (a != messages::AuthResult::kOk) {
      ++counters_.selects_unauthenticated;
      refuse(channel, type, m.sender_id, m.seq, refusal_t::REASON_UNAUTHENTICATED, "mac",
             messages::describe(a));
      return;
    }
  }
  if (m.sender_id <= 0 || m.request_id <= 0) {
    refuse(channel, type, m.sender_id, m.seq, refusal_t::REASON_OUT_OF_RANGE, "request_id",
           "sender_id and request_id must be > 0");
    return;
  }
  if (!select_seqs_.is_newer(m.sender_id, m.seq)) {
    ++counters_.selects_replayed;
    refuse(channel, type, m.sender_id, m.seq, refusal_t::REASON_STALE, "seq",
           fmt::format("seq {} is not above {}, the newest from this sender (a duplicate or a "
                       "replay; each selection needs a new seq)",
                       m.seq, select_seqs_.find(m.sender_id)->seq));
    return;
  }
  select_seqs_.record(m.sender_id, m.seq);
  if (m.action < controller_select_t::ACTION_SELECT ||
      m.action > controller_select_t::ACTION_UPDATE_PARAMS) {
    refuse(channel, type, m.sender_id, m.seq, refusal_t::REASON_UNKNOWN_CODE, "action",
           fmt::format("unknown action {}", m.action));
    return;
  }
  if (!m.extra_config.empty()) {
    refuse(channel, type, m.sender_id, m.seq, refusal_t::REASON_NOT_ALLOWED, "extra_config",
           "no law of this controller takes extra configuration");
    return;
  }
  ParameterValues values;
  for (int i = 0; i < m.num_params; ++i) {
    values[m.param_names[static_cast<std::size_t>(i)]].push_back(
        m.param_values[static_cast<std::size_t>(i)]);
  }
  if (m.apply_at_utime < 0) {
    refuse(channel, type, m.sender_id, m.seq, refusal_t::REASON_OUT_OF_RANGE, "apply_at_utime",
           "must be >= 0 (0 = at the next state)");
    return;
  }
  const bool later = m.apply_at_utime > 0 && (!have_state_ || m.apply_at_utime > state_utime_);
  if (!have_state_ || later) {
    // Held until its time (a law is activated from a state, so a request before the first state
    // waits for it too).
    if (schedule_.from_bus() >= kMaxScheduled) {
      refuse(channel, type, m.sender_id, m.seq, refusal_t::REASON_NOT_ALLOWED, "apply_at_utime",
             fmt::format("{} scheduled requests are already waiting (the limit)", kMaxScheduled));
      last_request_id_ = m.request_id;
      last_request_sender_ = m.sender_id;
      last_request_result_ = controller_status_t::RESULT_REFUSED;
      publish_status();
      return;
    }
    TimedRequest t;
    t.apply_utime = m.apply_at_utime;
    t.from_bus = true;
    t.sender = m.sender_id;
    t.request_id = m.request_id;
    t.action = m.action;
    t.law = m.law_name;
    t.values = values;
    t.origin = fmt::format("request {} of sender {}", m.request_id, m.sender_id);
    schedule_.add(std::move(t));
    if (later) {
      last_request_id_ = m.request_id;
      last_request_sender_ = m.sender_id;
      last_request_result_ = controller_status_t::RESULT_SCHEDULED;
      publish_status();
    }
    return;
  }
  handle_select(m.sender_id, m.request_id, m.action, m.law_name, values);
}

void ControllerCore::apply_due(std::int64_t utime, std::int64_t sim_utime) {
  // Scenario events are due by sim time, requests by state time: the same clock in lockstep
  // (sim_utime == utime, so the due ones are a prefix of the schedule), different ones in realtime
  // (wall time there), so the earliest due entry in (apply_utime, arrival) order goes first.
  while (auto next = schedule_.take_due(utime, sim_utime)) {
    TimedRequest t = std::move(*next);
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

void ControllerCore::hold_set_point(const Eigen::VectorXd& q) {
  reference_.hold(q);  // a reference still on the decoding thread arrived before this
}

void ControllerCore::handle_select(std::int64_t sender, std::int64_t request_id, int action,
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
// Reference

Reference ControllerCore::reference_at(std::int64_t utime) {
  Reference ref = reference_.at(utime);
  ref.objective = objectives_->current();
  return ref;
}

void ControllerCore::on_reference(const std::string& channel, const void* data, int size) {
  const char* type = "reference_trajectory_t";
  if (auto bad = wire::reference_counts_problem(data, size, reference_trajectory_t::getHash())) {
    refuse(channel, type, 0, -1, refusal_t::REASON_DECODE_FAILED, "", *bad);
    return;
  }
  // A re-send of the trajectory in force (same sender and id, version not higher) is ignored
  // before decode, as after it below: a multi-megabyte trajectory re-sent every resend period
  // would otherwise cost a full decode each time (~40 ms for 20,000 knots of the Panda). So is
  // a re-send of the version waiting on the decoding thread.
  const auto key = wire::reference_key(data, size);
  if (key && key->sender_id > 0 && key->trajectory_id > 0) {
    if (not_newer(*key, reference_.key())) return;
    if (pending_key_ && not_newer(*key, *pending_key_)) return;
  }
  // Large ones go to the decoding thread; so does any reference while one is there, so that
  // references take effect in the order they arrived.
  if (decoder_ && (static_cast<std::size_t>(size) > options_.async_reference_bytes ||
                   decoder_->outstanding() > 0)) {
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    ReferenceDecoder::Job job{channel, {bytes, bytes + size}, reference_.generation()};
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
  apply_reference(channel, prepare_reference(data, size, robot_.model.name, joint_names_), false);
}

void ControllerCore::apply_reference(const std::string& channel, ReferenceResult result,
                                     bool superseded) {
  if (const auto* no = std::get_if<ReferenceRefusal>(&result)) {
    refuse(channel, "reference_trajectory_t", no->sender_id, no->seq, no->reason, no->field,
           no->text);
    return;
  }
  if (superseded) return;
  reference_.take(std::move(std::get<PreparedReference>(result)));  // unless a re-send
}

void ControllerCore::collect_references() {
  if (!decoder_) return;
  while (auto done = decoder_->take()) {
    ++counters_.references_decoded_aside;
    apply_reference(done->channel, std::move(done->result),
                    done->generation != reference_.generation());
  }
  if (decoder_->outstanding() == 0) pending_key_.reset();
}

void ControllerCore::on_objective(const std::string& channel, const void* data, int size) {
  const ObjectiveInput::Outcome r = objectives_->receive(data, size);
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
void ControllerCore::on_payload(const arm_msgs::plant_payload_t& m, const std::string& channel) {
  const char* type = "plant_payload_t";
  if (m.sender_id == payload_sender_ && m.seq <= payload_seq_) return;  // older or repeated
  const Eigen::Vector3d com(m.com[0], m.com[1], m.com[2]);
  if (!std::isfinite(m.mass) || !com.allFinite()) {
    refuse(channel, type, m.sender_id, m.seq, refusal_t::REASON_NOT_FINITE, "mass",
           "payload mass and com must be finite");
    return;
  }
  if (m.mass < 0.0) {
    refuse(channel, type, m.sender_id, m.seq, refusal_t::REASON_OUT_OF_RANGE, "mass",
           fmt::format("payload mass {} kg is negative", m.mass));
    return;
  }
  payload_sender_ = m.sender_id;
  payload_seq_ = m.seq;
  ++counters_.payloads_received;
  if (m.mass == payload_mass_ && com == payload_com_) return;  // a re-send
  truth_ = truth_model(robot_.model, m.mass, com);
  payload_mass_ = m.mass;
  payload_com_ = com;
  switch_->update_robot_model(truth_);
  robot_changed_ = true;  // V, the envelope and the rest are not carried across the change
  if (options_.log) {
    fmt::print(stderr, "{}: plant payload {} kg at ({}, {}, {}) m on '{}' (truth for {})\n",
               options_.node_name, m.mass, com.x(), com.y(), com.z(), m.body, channels_.estimate);
  }
}

}  // namespace arm::controller
