#include "objective_input.hpp"

#include "arm/messages/decode.hpp"
#include "arm/planner/objective_wire.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/task_objective_t.hpp"

namespace arm::controller {

ObjectiveInput::Outcome ObjectiveInput::receive(const void* data, int size) {
  using arm_msgs::refusal_t;
  Outcome out;
  if (auto bad = planner::wire::objective_counts_problem(data, size)) {
    out.reason_code = refusal_t::REASON_DECODE_FAILED;
    out.text = *bad;
    return out;
  }
  std::string why;
  const auto m = messages::decode<arm_msgs::task_objective_t>(data, size, &why);
  if (!m) {
    out.reason_code = refusal_t::REASON_DECODE_FAILED;
    out.text = why;
    return out;
  }
  out.sender = m->sender_id;
  out.seq = m->seq;
  if (m->sender_id <= 0) {
    out.reason_code = refusal_t::REASON_OUT_OF_RANGE;
    out.field = "sender_id";
    out.text = "must be > 0";
    return out;
  }
  if (current_ && m->sender_id == sender_ && m->objective_id == current_->id &&
      m->version <= current_->version) {
    out.kind = Outcome::Kind::kResend;
    return out;
  }
  planner::wire::Converted c = planner::wire::objective_from_message(*m, model_);
  if (!c.objective) {
    out.reason_code = c.error.reason_code;
    out.field = c.error.field;
    out.text = c.error.text;
    return out;
  }
  current_ = std::make_shared<const task::Objective>(std::move(*c.objective));
  sender_ = m->sender_id;
  ++accepted_;
  out.kind = Outcome::Kind::kAccepted;
  return out;
}

void ObjectiveInput::set(std::shared_ptr<const task::Objective> objective, std::int64_t sender) {
  current_ = std::move(objective);
  sender_ = sender;
  ++accepted_;
}

void ObjectiveInput::clear() {
  current_.reset();
  sender_ = 0;
}

}  // namespace arm::controller
