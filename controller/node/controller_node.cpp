#include "controller_node.hpp"

#include <fmt/format.h>

#include <lcm/lcm-cpp.hpp>
#include <stdexcept>

#include "arm/messages/decode.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "controller_wire.hpp"

namespace arm::controller {

namespace {

using arm_msgs::arm_state_t;
using arm_msgs::controller_select_t;
using arm_msgs::refusal_t;

constexpr double kMaxWaitSlice = 0.02;  // [s] longest blocking wait in run()

}  // namespace

// The core's outputs onto the bus; the newest command's bytes are kept for lockstep re-sends.
class ControllerNode::BusPublisher final : public ControllerPublisher {
 public:
  explicit BusPublisher(lcm::LCM& lcm) : lcm_(lcm) {}
  void bind(const ControllerChannels& channels) { ch_ = &channels; }

  void command(const arm_msgs::arm_command_t& m) override {
    const int size = m.getEncodedSize();
    command_bytes_.resize(static_cast<std::size_t>(size));
    m.encode(command_bytes_.data(), 0, size);
    command_again();
  }
  void command_again() override {
    lcm_.publish(ch_->command, command_bytes_.data(),
                 static_cast<unsigned int>(command_bytes_.size()));
  }
  void status(const arm_msgs::controller_status_t& m) override { lcm_.publish(ch_->status, &m); }
  void lyapunov(const arm_msgs::lyapunov_report_t& m) override { lcm_.publish(ch_->lyapunov, &m); }
  void refusal(const arm_msgs::refusal_t& m) override { lcm_.publish(ch_->refusal, &m); }
  void stall(const arm_msgs::stall_event_t& m) override { lcm_.publish(ch_->stall, &m); }
  void estimate(const arm_msgs::parameter_estimate_t& m) override {
    lcm_.publish(ch_->estimate, &m);
  }

 private:
  lcm::LCM& lcm_;
  const ControllerChannels* ch_ = nullptr;
  std::vector<std::uint8_t> command_bytes_;  // the newest command as published
};

ControllerNode::ControllerNode(lcm::LCM& lcm, const model::RobotDescription& robot,
                               const ControllerNodeOptions& options)
    : lcm_(lcm), publisher_(std::make_unique<BusPublisher>(lcm)) {
  if (!lcm_.good()) throw std::invalid_argument("the LCM instance is not usable");
  core_ = std::make_unique<ControllerCore>(robot, options, *publisher_);
  const ControllerChannels& ch = core_->channels();
  publisher_->bind(ch);
  subscriptions_.push_back(lcm_.subscribe(ch.state, &ControllerNode::on_state, this));
  subscriptions_.back()->setQueueCapacity(options.state_queue_capacity);
  subscriptions_.push_back(lcm_.subscribe(ch.select, &ControllerNode::on_select, this));
  subscriptions_.push_back(lcm_.subscribe(ch.reference, &ControllerNode::on_reference, this));
  subscriptions_.push_back(lcm_.subscribe(ch.objective, &ControllerNode::on_objective, this));
  subscriptions_.push_back(lcm_.subscribe(ch.payload, &ControllerNode::on_payload, this));
}

ControllerNode::~ControllerNode() {
  for (lcm::Subscription* s : subscriptions_) {
    if (s != nullptr) lcm_.unsubscribe(s);
  }
}

void ControllerNode::on_state(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const double received = core_->wall();
  const char* type = "arm_state_t";
  const int size = static_cast<int>(rbuf->data_size);
  if (auto bad = wire::state_counts_problem(rbuf->data, size, arm_state_t::getHash())) {
    core_->refuse(channel, type, 0, -1, refusal_t::REASON_DECODE_FAILED, "", *bad);
    return;
  }
  std::string why;
  const auto s = messages::decode<arm_state_t>(rbuf->data, size, &why);
  if (!s) {
    core_->refuse(channel, type, 0, -1, refusal_t::REASON_DECODE_FAILED, "", why);
    return;
  }
  core_->on_state(*s, channel, received);
}

void ControllerNode::on_select(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const char* type = "controller_select_t";
  const int size = static_cast<int>(rbuf->data_size);
  if (auto bad = wire::select_counts_problem(rbuf->data, size, controller_select_t::getHash())) {
    core_->refuse(channel, type, 0, -1, refusal_t::REASON_DECODE_FAILED, "", *bad);
    return;
  }
  std::string why;
  const auto m = messages::decode<controller_select_t>(rbuf->data, size, &why);
  if (!m) {
    core_->refuse(channel, type, 0, -1, refusal_t::REASON_DECODE_FAILED, "", why);
    return;
  }
  core_->on_select(*m, channel);
}

void ControllerNode::on_reference(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  core_->on_reference(channel, rbuf->data, static_cast<int>(rbuf->data_size));
}

void ControllerNode::on_objective(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  core_->on_objective(channel, rbuf->data, static_cast<int>(rbuf->data_size));
}

void ControllerNode::on_payload(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  std::string why;
  const auto m = messages::decode<arm_msgs::plant_payload_t>(
      rbuf->data, static_cast<int>(rbuf->data_size), &why);
  if (!m) {
    core_->refuse(channel, "plant_payload_t", 0, -1, refusal_t::REASON_DECODE_FAILED, "", why);
    return;
  }
  core_->on_payload(*m, channel);
}

std::string ControllerNode::banner() const {
  const ControllerNodeOptions& o = core_->options();
  const ControllerChannels& ch = core_->channels();
  const model::Model& robot = core_->robot().model;
  const auto& guard = core_->guard();
  return fmt::format(
             "{}: robot {} ({} joints), {} clock, session {}, law {}; listens on {}, {}, {}, {}; "
             "publishes {}, {}, {}, {}, {}; torque-jump bound {} N m, state timeout {} s",
             o.node_name, robot.name, robot.dof(),
             o.clock == ControllerClock::kLockstep ? "lockstep" : "realtime", core_->session(),
             o.law.empty() ? "none" : o.law, ch.state, ch.select, ch.reference, ch.objective,
             ch.command, ch.status, ch.lyapunov, ch.stall, ch.refusal, o.max_torque_jump,
             o.state_timeout) +
         (guard ? fmt::format("; certificate guard: {} after {} CERT_VIOLATED reports{}",
                              o.guard->law, o.guard->violations,
                              o.guard->envelope ? " or an envelope exit" : "")
                : std::string()) +
         (o.auth_key ? "; commands signed, selections must be signed (authentication on)" : "");
}

std::string ControllerNode::summary_line() const {
  const ControllerNodeOptions& o = core_->options();
  const LawSwitch& sw = core_->law_switch();
  const auto& guard = core_->guard();
  const auto& c = core_->counters();
  return fmt::format(
             "{}: {} cycles, commands sent {} ({} re-sent), states missed {}, inputs refused {}, "
             "selections answered {} (swaps {}, refused {}), state timeouts {}, law faults {}, "
             "certificate violations {}, objectives {}, stalls {} (re-sent {})",
             o.node_name, c.cycles, c.commands_sent, c.command_resends, c.states_missed,
             c.inputs_refused, c.selects_answered, sw.num_swaps(), sw.num_refusals(),
             c.state_timeouts, c.law_faults, c.lyapunov_violations, c.objectives_accepted,
             c.stalls_reported, c.stall_resends) +
         (c.selects_replayed > 0 ? fmt::format(", replayed selections {}", c.selects_replayed)
                                 : std::string()) +
         (c.state_jumps_refused > 0 || c.state_resyncs > 0
              ? fmt::format(", state seq jumps refused {} (re-syncs {})", c.state_jumps_refused,
                            c.state_resyncs)
              : std::string()) +
         (o.auth_key ? fmt::format(", unauthenticated selections {}", c.selects_unauthenticated)
                     : std::string()) +
         (guard && guard->tripped()
              ? fmt::format(", certificate guard tripped at t = {:.4f} s ({})", guard->trip()->time,
                            guard->trip()->text)
              : std::string()) +
         (c.references_decoded_aside > 0 || c.references_busy > 0
              ? fmt::format(", references decoded aside {} (refused as busy {})",
                            c.references_decoded_aside, c.references_busy)
              : std::string());
}

int ControllerNode::run() {
  while (!stop_.load(std::memory_order_relaxed)) {
    const int r = lcm_.handleTimeout(static_cast<int>(kMaxWaitSlice * 1000));
    if (r < 0) {
      if (stop_.load()) break;
      fmt::print(stderr, "{}: error: LCM handle failed; check --lcm-url\n",
                 core_->options().node_name);
      return 3;
    }
    poll();
  }
  return 0;
}

}  // namespace arm::controller
