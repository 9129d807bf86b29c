#include "planner_node.hpp"

#include <fmt/format.h>

#include <lcm/lcm-cpp.hpp>
#include <optional>
#include <stdexcept>

#include "arm/messages/decode.hpp"
#include "arm/messages/wire_reader.hpp"
#include "arm/planner/objective_wire.hpp"
#include "arm/planner/planner_registry.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "arm_msgs/supervisor_event_t.hpp"
#include "arm_msgs/task_objective_t.hpp"

namespace arm::planner {

namespace {

constexpr double kMaxWaitSlice = 0.02;  // [s]

// The stall's joint count against the packet, before decode() allocates for it (wire_reader.hpp).
std::optional<std::string> stall_counts_problem(const void* data, int size) {
  messages::wire::Reader r{static_cast<const unsigned char*>(data), size};
  if (auto bad = messages::wire::fingerprint(r, arm_msgs::stall_event_t::getHash())) return bad;
  // header (3 int64), reason_code, reason, law_name, objective_id, objective_version, state_seq
  std::int32_t n = 0;
  if (!r.skip(3 * 8 + 4) || !r.string() || !r.string() || !r.skip(8 + 4 + 8) || !r.i32(n))
    return std::nullopt;                                              // short: decode() says so
  return messages::wire::fits("num_joints", n, std::int64_t{16}, r);  // q, qd
}
}  // namespace

// The core's outputs onto the bus, each on its channel.
class PlannerNode::Publisher final : public PlannerPublisher {
 public:
  explicit Publisher(lcm::LCM& lcm) : lcm_(lcm) {}
  void set_channels(const PlannerChannels& channels) { channels_ = channels; }
  void plan_status(const arm_msgs::plan_status_t& m) override {
    lcm_.publish(channels_.plan_status, &m);
  }
  void objective(const arm_msgs::task_objective_t& m) override {
    lcm_.publish(channels_.objective, &m);
  }
  void select(const arm_msgs::controller_select_t& m) override {
    lcm_.publish(channels_.select, &m);
  }
  void trajectory(const arm_msgs::reference_trajectory_t& m) override {
    lcm_.publish(channels_.reference, &m);
  }
  void refusal(const arm_msgs::refusal_t& m) override { lcm_.publish(channels_.refusal, &m); }
  void supervisor(const arm_msgs::supervisor_event_t& m) override {
    lcm_.publish(channels_.supervisor, &m);
  }

 private:
  lcm::LCM& lcm_;
  PlannerChannels channels_;
};

PlannerNode::PlannerNode(lcm::LCM& lcm, const model::RobotDescription& robot,
                         const PlannerNodeOptions& options)
    : lcm_(lcm) {
  if (!lcm_.good()) throw std::invalid_argument("the LCM instance is not usable");
  publisher_ = std::make_unique<Publisher>(lcm_);
  core_ = std::make_unique<PlannerCore>(robot, options, *publisher_);
  const PlannerChannels& ch = core_->channels();
  publisher_->set_channels(ch);
  if (core_->supervised()) {
    subscriptions_.push_back(lcm_.subscribe(ch.stall, &PlannerNode::on_stall, this));
  }
  subscriptions_.push_back(lcm_.subscribe(ch.request, &PlannerNode::on_request, this));
  subscriptions_.push_back(lcm_.subscribe(ch.state, &PlannerNode::on_state, this));
  subscriptions_.push_back(lcm_.subscribe(ch.status_in, &PlannerNode::on_status, this));
}

PlannerNode::~PlannerNode() {
  for (lcm::Subscription* s : subscriptions_) {
    if (s != nullptr) lcm_.unsubscribe(s);
  }
}

std::string PlannerNode::banner() const {
  const PlannerChannels& ch = core_->channels();
  const PlannerNodeOptions& o = core_->options();
  const model::RobotDescription& robot = core_->robot();
  return fmt::format(
      "{}: robot {} ({} joints), session {}; listens on {}, {}, {}; publishes {}, {}, {}, "
      "{}, {}; methods: objective, navigation, {}{}",
      o.node_name, robot.model.name, robot.model.dof(), core_->session(), ch.request, ch.state,
      ch.status_in, ch.plan_status, ch.objective, ch.reference, ch.select, ch.refusal,
      known_planner_list(),
      core_->supervised()
          ? fmt::format("; supervisor on ({} on {}, {} within {} s, hand back within {})",
                        ch.supervisor, ch.stall, o.supervisor.planner, o.supervisor.time_limit,
                        o.supervisor.handback_distance)
          : "");
}

std::string PlannerNode::summary_line() const {
  const auto& c = core_->counters();
  return fmt::format(
      "{}: requests {} ({} failed), objectives published {} (re-sent {}), trajectories "
      "published {} (re-sent {}), selections sent {}, inputs refused {}{}",
      core_->options().node_name, c.requests, c.requests_refused, c.objectives_published,
      c.objective_resends, c.trajectories_published, c.trajectory_resends, c.selects_sent,
      c.inputs_refused,
      core_->supervised()
          ? fmt::format(", stalls received {} (re-sends ignored {}), supervisor plans {}, "
                        "supervisor events {} (re-sent {}), re-selections {}",
                        c.stalls_received, c.stall_resends, c.supervisor_plans, c.supervisor_events,
                        c.supervisor_resends, c.supervisor_reselects)
          : "");
}

// ---------------------------------------------------------------------------------------------
// Handlers: check the counts, decode, hand to the core

void PlannerNode::on_state(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
  // A malformed state is the controller's to refuse (it is subscribed too), so it is skipped
  // here without a refusal. The count check first: decode() would allocate what a short
  // packet's num_joints claims.
  if (messages::wire::state_counts_problem(rbuf->data, static_cast<int>(rbuf->data_size),
                                           arm_msgs::arm_state_t::getHash())) {
    return;
  }
  const auto s =
      messages::decode<arm_msgs::arm_state_t>(rbuf->data, static_cast<int>(rbuf->data_size));
  if (s) core_->state(*s);
}

void PlannerNode::on_status(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
  const auto s = messages::decode<arm_msgs::controller_status_t>(rbuf->data,
                                                                 static_cast<int>(rbuf->data_size));
  if (s) core_->status(*s);
}

void PlannerNode::on_request(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
  const int size = static_cast<int>(rbuf->data_size);
  if (auto bad = wire::request_counts_problem(rbuf->data, size)) {
    core_->request_undecodable(*bad);
    return;
  }
  std::string why;
  const auto m = messages::decode<arm_msgs::planner_request_t>(rbuf->data, size, &why);
  if (!m) {
    core_->request_undecodable(why);
    return;
  }
  core_->request(*m);
}

void PlannerNode::on_stall(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
  if (auto bad = stall_counts_problem(rbuf->data, static_cast<int>(rbuf->data_size))) {
    core_->stall_undecodable(*bad);
    return;
  }
  std::string why;
  const auto m = messages::decode<arm_msgs::stall_event_t>(rbuf->data,
                                                           static_cast<int>(rbuf->data_size), &why);
  if (!m) {
    core_->stall_undecodable(why);
    return;
  }
  core_->stall(*m);
}

int PlannerNode::run() {
  while (!stop_.load(std::memory_order_relaxed)) {
    const int r = lcm_.handleTimeout(static_cast<int>(kMaxWaitSlice * 1000));
    if (r < 0) {
      if (stop_.load()) break;
      fmt::print(stderr, "{}: error: LCM handle failed; check --lcm-url\n",
                 core_->options().node_name);
      return 3;
    }
  }
  return 0;
}

}  // namespace arm::planner
