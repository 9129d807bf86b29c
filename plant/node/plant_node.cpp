#include "plant_node.hpp"

#include <fmt/format.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <stdexcept>

#include "arm/messages/decode.hpp"
#include "arm/messages/node_support.hpp"
#include "arm/planner/objective_wire.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "wire_check.hpp"

namespace arm::plant {

namespace {

using arm_msgs::sim_control_t;

constexpr int kRefusalsLogged = 5;  // per channel, then one line per kRefusalLogEvery
constexpr std::int64_t kRefusalLogEvery = 1000;
constexpr double kMaxWaitSlice = 0.02;  // [s] longest single wait, so request_stop() is seen fast
constexpr double kMaxLag = 0.1;         // [s] realtime lag after which the loop resynchronises

}  // namespace

// The core's outputs onto the bus: states encoded once (a re-send publishes the same bytes),
// refusals published and the first ones printed, payloads published.
class PlantNode::Publisher final : public PlantPublisher {
 public:
  Publisher(lcm::LCM& lcm, const PlantNodeOptions& options, const PlantNode& node)
      : lcm_(lcm), options_(options), node_(node) {}

  bool state(const arm_msgs::arm_state_t& s) override {
    const int size = s.getEncodedSize();
    state_bytes_.resize(static_cast<std::size_t>(size));
    if (s.encode(state_bytes_.data(), 0, size) != size ||
        lcm_.publish(node_.ch_state_, state_bytes_.data(), static_cast<unsigned int>(size)) != 0) {
      fmt::print(stderr,
                 "{}: error: could not publish {} (LCM publish failed); check --lcm-url and the "
                 "network\n",
                 options_.node_name, node_.ch_state_);
      return false;
    }
    return true;
  }

  void state_again() override {
    lcm_.publish(node_.ch_state_, state_bytes_.data(),
                 static_cast<unsigned int>(state_bytes_.size()));
  }

  void payload(const arm_msgs::plant_payload_t& m) override { lcm_.publish(node_.ch_payload_, &m); }

  void refusal(const arm_msgs::refusal_t& r) override {
    const int size = r.getEncodedSize();
    scratch_.resize(static_cast<std::size_t>(size));
    if (r.encode(scratch_.data(), 0, size) == size) {
      lcm_.publish(node_.ch_refusal_, scratch_.data(), static_cast<unsigned int>(size));
    }
    const std::int64_t count = r.num_refused;
    if (options_.log_refusals && (count <= kRefusalsLogged || count % kRefusalLogEvery == 0)) {
      fmt::print(stderr, "{}: refused {} #{} on {} (sender {}, seq {}): {} {}{}{}\n",
                 options_.node_name, r.type_name, count, r.channel, r.offending_sender_id,
                 r.offending_seq, reason_name(static_cast<Reason>(r.reason_code)),
                 r.field.empty() ? "" : r.field + ": ", r.reason,
                 count == kRefusalsLogged
                     ? fmt::format(" (further refusals are counted and published on {})",
                                   node_.ch_refusal_)
                     : "");
    }
  }

 private:
  lcm::LCM& lcm_;
  const PlantNodeOptions& options_;
  const PlantNode& node_;
  std::vector<std::uint8_t> state_bytes_;  // the newest state as published (re-sent unchanged)
  std::vector<std::uint8_t> scratch_;
};

PlantNode::PlantNode(lcm::LCM& lcm, const model::RobotDescription& robot,
                     const PlantOptions& plant_options, const PlantNodeOptions& options)
    : lcm_(lcm), options_(options) {
  if (!lcm_.good())
    throw std::invalid_argument("the LCM instance is not usable (lcm.good() is false)");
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
  ch_objective_ = options_.prefix + "/ARM_OBJECTIVE";
  start_wall_ = messages::steady_seconds();
  publisher_ = std::make_unique<Publisher>(lcm_, options_, *this);
  PlantClocks clocks;
  clocks.steady = [this] { return now(); };
  clocks.utime = [] {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  core_ = std::make_unique<PlantCore>(robot, plant_options, options_,
                                      PlantCoreChannels{ch_command_, ch_sim_, ch_objective_},
                                      std::move(clocks), *publisher_);

  subscriptions_.push_back(lcm_.subscribe(ch_command_, &PlantNode::on_command, this));
  subscriptions_.back()->setQueueCapacity(options_.command_queue_capacity);
  subscriptions_.push_back(lcm_.subscribe(ch_sim_, &PlantNode::on_sim_control, this));
  subscriptions_.push_back(lcm_.subscribe(ch_objective_, &PlantNode::on_objective, this));
}

PlantNode::~PlantNode() {
  for (lcm::Subscription* sub : subscriptions_) {
    if (sub != nullptr) lcm_.unsubscribe(sub);
  }
}

double PlantNode::now() const { return messages::steady_seconds() - start_wall_; }

std::string PlantNode::banner() const {
  const model::Model& m = core_->plant().model();
  const PlantOptions& o = core_->plant().options();
  std::string joints;
  for (const auto& b : m.bodies) joints += (joints.empty() ? "" : ", ") + b.joint.name;
  return fmt::format(
             "{}: robot {} ({} joints: {}), {} clock, dt {} s x {} substeps ({}), motors {}, "
             "session {} (start nonce {:#018x}{}); "
             "publishes {} and {}, "
             "listens on {}, {} and {}; watchdog {:.3f} s{}",
             options_.node_name, m.name, m.dof(), joints,
             options_.clock == ClockMode::kLockstep ? "lockstep" : "realtime", o.dt,
             core_->plant().substeps(), integrator_name(o.integrator), o.motors ? "on" : "off",
             core_->session(), static_cast<std::uint64_t>(core_->nonce()),
             options_.sender_id > 0 && options_.clock == ClockMode::kLockstep
                 ? ", fixed: lockstep with a fixed --sender-id"
                 : "",
             ch_state_, ch_refusal_, ch_command_, ch_sim_, ch_objective_, options_.watchdog_timeout,
             options_.clock == ClockMode::kRealtime
                 ? fmt::format(", state every {} step(s) ({:.1f} Hz), {}", core_->decimation(),
                               1.0 / (core_->decimation() * o.dt),
                               options_.max_command_age > 0.0
                                   ? fmt::format("commands answering a state older than "
                                                 "{:.3f} s refused",
                                                 options_.max_command_age)
                                   : std::string("no command age limit"))
                 : fmt::format(", re-send after {:.3f} s", options_.resend_interval)) +
         (options_.auth_key ? "; commands must be signed (authentication on)" : "");
}

PlantNodeSummary PlantNode::summary() const {
  PlantNodeSummary s = core_->summary();
  s.realtime_overruns = realtime_overruns_;
  return s;
}

std::string PlantNode::summary_line() const {
  const PlantNodeSummary s = summary();
  std::string line = fmt::format(
      "{}: {} steps ({:.3f} s sim), {} states ({} re-sent), commands applied {} / refused {} / "
      "re-sends ignored {}, "
      "watchdog trips {}, sim controls applied {} / refused {}",
      options_.node_name, s.steps, static_cast<double>(s.steps) * core_->plant().dt(),
      s.states_published, s.state_resends, s.commands_applied, s.commands_refused,
      s.commands_ignored, s.watchdog_trips, s.sim_controls_applied, s.sim_controls_refused);
  if (s.realtime_overruns > 0)
    line += fmt::format(", fell behind real time {} times", s.realtime_overruns);
  if (s.command_jumps_refused > 0 || s.command_resyncs > 0)
    line += fmt::format(", command seq jumps refused {} (re-syncs {})", s.command_jumps_refused,
                        s.command_resyncs);
  if (options_.auth_key)
    line += fmt::format(", unauthenticated commands {}", s.commands_unauthenticated);
  if (s.obstacle_changes > 0 || s.objectives_applied > 0 || s.objectives_ignored > 0 ||
      s.objectives_refused > 0) {
    line += fmt::format(
        ", obstacle changes {} (objectives applied {} / ignored in lockstep {} / refused {})",
        s.obstacle_changes, s.objectives_applied, s.objectives_ignored, s.objectives_refused);
  }
  return line;
}

// ---------------------------------------------------------------------------------------------
// Handlers: check the counts, decode, hand to the core

void PlantNode::on_command(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
  if (auto bad = command_counts_problem(rbuf->data, static_cast<int>(rbuf->data_size),
                                        arm_msgs::arm_command_t::getHash())) {
    core_->command_undecodable(*bad);
    return;
  }
  std::string why;
  const auto msg = messages::decode<arm_msgs::arm_command_t>(
      rbuf->data, static_cast<int>(rbuf->data_size), &why);
  if (!msg) {
    core_->command_undecodable(why);
    return;
  }
  core_->command(*msg);
}

void PlantNode::on_sim_control(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
  if (auto bad = sim_control_counts_problem(rbuf->data, static_cast<int>(rbuf->data_size),
                                            sim_control_t::getHash())) {
    core_->sim_control_undecodable(*bad);
    return;
  }
  std::string why;
  const auto msg =
      messages::decode<sim_control_t>(rbuf->data, static_cast<int>(rbuf->data_size), &why);
  if (!msg) {
    core_->sim_control_undecodable(why);
    return;
  }
  core_->sim_control(*msg);
}

void PlantNode::on_objective(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
  const int size = static_cast<int>(rbuf->data_size);
  if (auto bad = planner::wire::objective_counts_problem(rbuf->data, size)) {
    core_->objective_undecodable(*bad);
    return;
  }
  std::string why;
  const auto msg = messages::decode<arm_msgs::task_objective_t>(rbuf->data, size, &why);
  if (!msg) {
    core_->objective_undecodable(why);
    return;
  }
  core_->objective(*msg);
}

// ---------------------------------------------------------------------------------------------
// Loop

void PlantNode::report_progress() {
  const double t = now();
  if (t - last_progress_wall_ < options_.progress_interval) return;
  const PlantNodeSummary summary = core_->summary();
  const std::int64_t steps = summary.steps;
  const double wall = t - last_progress_wall_;
  const double rate = static_cast<double>(steps - last_progress_steps_) / wall;  // [steps/s]
  const double sim = static_cast<double>(steps) * core_->plant().dt();
  const std::int64_t max_steps = core_->max_steps();
  const std::string of =
      max_steps > 0
          ? fmt::format(" of {:.3f} s", static_cast<double>(max_steps) * core_->plant().dt())
          : std::string();
  fmt::print(stderr,
             "{}: progress: t = {:.3f} s sim{}, {:.0f} steps/s, real-time factor {:.2f}, commands "
             "applied {}, refused {}\n",
             options_.node_name, sim, of, rate, rate * core_->plant().dt(),
             summary.commands_applied, summary.commands_refused);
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
  return failed_ || core_->failed() ? 3 : rc;
}

bool PlantNode::begin_lockstep() {
  drain();  // anything that arrived before the first state meets the start guard
  return !failed_ && !core_->failed() && core_->publish_state();
}

PlantNode::LockstepPoll PlantNode::poll_lockstep() {
  if (failed_ || core_->failed()) return LockstepPoll::kFailed;
  if (stop_.load(std::memory_order_relaxed)) return LockstepPoll::kDone;
  switch (core_->poll_lockstep()) {
    case PlantCore::Lockstep::kStepped:
      if (options_.progress_interval > 0.0) report_progress();
      return LockstepPoll::kStepped;
    case PlantCore::Lockstep::kWaiting:
      return LockstepPoll::kWaiting;
    case PlantCore::Lockstep::kDone:
      return LockstepPoll::kDone;
    case PlantCore::Lockstep::kFailed:
      break;
  }
  return LockstepPoll::kFailed;
}

int PlantNode::run_lockstep() {
  if (!begin_lockstep()) return 3;
  for (;;) {
    switch (poll_lockstep()) {
      case LockstepPoll::kFailed:
        return 3;
      case LockstepPoll::kDone:
        return failed_ || core_->failed() ? 3 : 0;
      case LockstepPoll::kStepped:
        break;
      case LockstepPoll::kWaiting:
        wait_and_handle(core_->last_publish_time() + options_.resend_interval);
        break;
    }
  }
}

int PlantNode::run_realtime() {
  const double dt = core_->plant().dt();
  drain();
  if (failed_ || core_->failed() || !core_->publish_state()) return 3;
  double next_tick = now() + dt;
  while (!stop_.load(std::memory_order_relaxed) && !failed_ && !core_->failed() && !core_->done()) {
    wait_and_handle(next_tick);
    if (stop_.load(std::memory_order_relaxed) || failed_) break;
    const double t = now();
    if (t < next_tick) continue;
    drain(64);  // also when behind real time (then wait_and_handle returns at once)
    const std::int64_t steps = core_->plant().step_count();
    if (!core_->realtime_tick()) return 3;
    if (options_.progress_interval > 0.0 && core_->plant().step_count() != steps) report_progress();
    next_tick += dt;
    if (t - next_tick > kMaxLag) {
      ++realtime_overruns_;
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
  return failed_ || core_->failed() ? 3 : 0;
}

}  // namespace arm::plant
