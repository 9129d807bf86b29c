#include "feed.hpp"

#include <utility>

#include "arm/messages/decode.hpp"
#include "arm/messages/wire_reader.hpp"
#include "arm/planner/objective_wire.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "controller_wire.hpp"
#include "message_json.hpp"
#include "message_types.hpp"

namespace arm::viewer {

using nlohmann::json;

namespace {

constexpr std::size_t kMaxQueuedEvents = 512;  // a page that falls behind loses the oldest
constexpr std::size_t kMaxReferences = 8;      // trajectories kept for the joint error

// The array counts of a message against its packet, before decode() allocates for them (it
// resizes to the received count first: a short packet claiming 10^9 joints would allocate
// gigabytes). The checks the nodes and armlog use; tests/fuzz found the LYAPUNOV one missing.
bool counts_do_not_fit(const std::string& name, const void* data, int size) {
  namespace w = messages::wire;
  if (name == "ARM_STATE")
    return w::state_counts_problem(data, size, arm_msgs::arm_state_t::getHash()).has_value();
  if (name == "LYAPUNOV") {
    return w::lyapunov_counts_problem(data, size, arm_msgs::lyapunov_report_t::getHash())
        .has_value();
  }
  if (name == "ARM_REFERENCE") {
    return controller::wire::reference_counts_problem(data, size,
                                                      arm_msgs::reference_trajectory_t::getHash())
        .has_value();
  }
  if (name == "ARM_OBJECTIVE") {
    return planner::wire::objective_counts_problem(data, size).has_value();
  }
  if (name == "PLANNER_REQUEST")
    return planner::wire::request_counts_problem(data, size).has_value();
  if (name == "CONTROLLER_STATUS") {  // armlog's check: counts, then a full decode
    const armlog::TypeInfo* t = armlog::type_by_channel(name);
    return t != nullptr && !t->check(static_cast<const std::uint8_t*>(data), size).empty();
  }
  return false;
}

}  // namespace

Feed::Feed(std::unique_ptr<ArmGeometry> geometry) : geometry_(std::move(geometry)) {}

void Feed::event_locked(json j, const char* sticky_key) {
  if (sticky_key != nullptr) sticky_[sticky_key] = j;
  if (events_.size() >= kMaxQueuedEvents) events_.erase(events_.begin());
  events_.push_back(std::move(j));
}

void Feed::ingest(const std::string& name, const void* data, int size) {
  const std::lock_guard<std::mutex> lock(mutex_);
  ++ingested_;
  auto bad = [&] { ++malformed_; };
  if (counts_do_not_fit(name, data, size)) {
    bad();
    return;
  }
  if (name == "ARM_STATE") {
    if (auto m = messages::decode<arm_msgs::arm_state_t>(data, size)) {
      state_ = std::move(m);
      state_new_ = true;
    } else {
      bad();
    }
  } else if (name == "LYAPUNOV") {
    if (auto m = messages::decode<arm_msgs::lyapunov_report_t>(data, size)) {
      lyapunov_ = std::move(m);
      lyapunov_new_ = true;
      lyapunov_t_ = state_ ? static_cast<double>(state_->sim_utime) * 1e-6 : 0.0;
    } else {
      bad();
    }
  } else if (name == "CONTROLLER_STATUS") {
    if (auto m = messages::decode<arm_msgs::controller_status_t>(data, size)) {
      status_ = *m;
      event_locked(status_json(*m), "status");
    } else {
      bad();
    }
  } else if (name == "REFUSAL") {
    if (auto m = messages::decode<arm_msgs::refusal_t>(data, size)) {
      event_locked(refusal_json(*m), nullptr);
    } else {
      bad();
    }
  } else if (name == "PLAN_STATUS") {
    if (auto m = messages::decode<arm_msgs::plan_status_t>(data, size)) {
      event_locked(plan_status_json(*m), "plan_status");
    } else {
      bad();
    }
  } else if (name == "PLANNER_REQUEST") {
    if (auto m = messages::decode<arm_msgs::planner_request_t>(data, size)) {
      event_locked(task_json(*m), "task");
    } else {
      bad();
    }
  } else if (name == "ARM_OBJECTIVE") {
    if (auto m = messages::decode<arm_msgs::task_objective_t>(data, size)) {
      event_locked(task_json(*m), "task");
    } else {
      bad();
    }
  } else if (name == "ARM_REFERENCE") {
    // A re-send of a trajectory held (same sender, id and version) is skipped before decoding,
    // as the controller skips it: the planner re-sends every 0.1 s, and a 20,000-knot Panda
    // trajectory would otherwise be decoded and drawn again each time.
    if (const auto key = controller::wire::reference_key(data, size)) {
      const auto held = references_.find(key->trajectory_id);
      if (held != references_.end() && held->second.sender_id == key->sender_id &&
          held->second.version == key->version) {
        ++resends_skipped_;
        return;
      }
    }
    if (auto m = messages::decode<arm_msgs::reference_trajectory_t>(data, size)) {
      if (references_.size() >= kMaxReferences) references_.erase(references_.begin());
      json j = geometry_ ? geometry_->trajectory_json(*m)
                         : json{{"type", "trajectory"}, {"id", m->trajectory_id}};
      references_[m->trajectory_id] = std::move(*m);
      event_locked(std::move(j), "trajectory");
    } else {
      bad();
    }
  } else {
    --ingested_;  // a channel the page does not show
  }
}

json Feed::joint_error_locked(const arm_msgs::arm_state_t& s) {
  // A trajectory is sampled at this state's time. A set point, or a trajectory the feed never
  // saw, comes as q_d in the newest report: exact for a set point (constant between changes),
  // one report behind for a trajectory.
  const bool trajectory = status_ && status_->active_trajectory_id != 0;
  const auto it = trajectory ? references_.find(status_->active_trajectory_id) : references_.end();
  if (it == references_.end() || it->second.num_joints != s.num_joints) {
    if (!lyapunov_ || lyapunov_->num_joints != s.num_joints) return nullptr;
    json e = json::array();
    for (std::size_t i = 0; i < s.q.size(); ++i) e.push_back(s.q[i] - lyapunov_->q_desired[i]);
    return e;
  }
  const auto& ref = it->second;
  const auto knots = trajectory_knots(ref);
  if (knots.empty() || ref.interpolation < 1 || ref.interpolation > 4) return nullptr;
  const double t = static_cast<double>(s.utime - status_->active_trajectory_start_utime) * 1e-6;
  const auto r = controller::sample_trajectory(
      knots, static_cast<controller::Interpolation>(ref.interpolation), t);
  json e = json::array();
  for (std::size_t i = 0; i < s.q.size() && static_cast<Eigen::Index>(i) < r.q.size(); ++i)
    e.push_back(s.q[i] - r.q(static_cast<Eigen::Index>(i)));
  return e;
}

json Feed::state_locked(const arm_msgs::arm_state_t& s) {
  json j = state_json(s);
  j["frames"] = geometry_ ? geometry_->frames(s.q) : json(nullptr);
  j["joint_error"] = joint_error_locked(s);
  return j;
}

json Feed::state_sample(const arm_msgs::arm_state_t& s) {
  const std::lock_guard<std::mutex> lock(mutex_);
  return state_locked(s);
}

json Feed::report_locked() const {
  json j = lyapunov_json(*lyapunov_);
  j["t"] = lyapunov_t_;
  return j;
}

json Feed::drain() {
  const std::lock_guard<std::mutex> lock(mutex_);
  json items = json::array();
  for (auto& e : events_) items.push_back(std::move(e));
  events_.clear();
  if (state_new_ && state_) items.push_back(state_locked(*state_));
  if (lyapunov_new_ && lyapunov_) items.push_back(report_locked());
  state_new_ = lyapunov_new_ = false;
  if (items.empty()) return nullptr;
  return {{"type", "batch"}, {"items", std::move(items)}};
}

json Feed::snapshot() {
  const std::lock_guard<std::mutex> lock(mutex_);
  json items = json::array();
  for (const char* key : {"task", "trajectory", "plan_status", "status"}) {
    const auto it = sticky_.find(key);
    if (it != sticky_.end()) items.push_back(it->second);
  }
  if (state_) items.push_back(state_locked(*state_));
  if (lyapunov_) items.push_back(report_locked());
  return {{"type", "batch"}, {"items", std::move(items)}};
}

void Feed::clear() {
  const std::lock_guard<std::mutex> lock(mutex_);
  events_.clear();
  sticky_.clear();
  state_.reset();
  lyapunov_.reset();
  status_.reset();
  references_.clear();
  state_new_ = lyapunov_new_ = false;
}

std::optional<arm_msgs::arm_state_t> Feed::newest_state() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

json Feed::robot_description() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return geometry_ ? geometry_->description() : json(nullptr);
}

long Feed::resends_skipped() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return resends_skipped_;
}

long Feed::malformed() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return malformed_;
}

long Feed::ingested() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return ingested_;
}

}  // namespace arm::viewer
