#include "fleet.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "scenario_nodes.hpp"

namespace arm::launch {

namespace {
// What is still queued after the last plant's run is delivered up to this many handler calls
// per arm (a bound: a run leaves a few status and estimate messages per arm, never this many).
constexpr int kMaxDrainPerArm = 1000;
// [ms] wait on the bus when no plant could step and nothing was queued (an arm waits for a
// re-send, or a node is paused); short, so that a stop request is seen at once.
constexpr int kIdleWaitMs = 10;
}  // namespace

std::string fleet_prefix(const Scenario& s, int index) {
  return fmt::format("{}_{}", s.channel_prefix(), index);
}

std::pair<int, std::vector<double>> parse_arm_values(const std::string& text, int arms, int dof) {
  const auto colon = text.find(':');
  const auto fail = [&](const std::string& why) {
    return std::invalid_argument(
        fmt::format("'{}': {} (expected I:q1,q2,... with I in 0..{} and "
                    "{} values in radians)",
                    text, why, arms - 1, dof));
  };
  if (colon == std::string::npos || colon == 0) throw fail("no arm index before ':'");
  char* end = nullptr;
  const std::string head = text.substr(0, colon);
  const long index = std::strtol(head.c_str(), &end, 10);
  if (end == nullptr || *end != '\0')
    throw fail(fmt::format("arm index '{}' is not an integer", head));
  if (index < 0 || index >= arms) throw fail(fmt::format("arm index {} is out of range", index));
  std::vector<double> q;
  std::size_t pos = colon + 1;
  while (pos <= text.size()) {
    const auto comma = text.find(',', pos);
    const std::string item =
        text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
      throw fail(fmt::format("value {} '{}' is not a finite number", q.size() + 1, item));
    }
    q.push_back(v);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (static_cast<int>(q.size()) != dof) {
    throw fail(fmt::format("{} values for a {}-joint arm", q.size(), dof));
  }
  return {static_cast<int>(index), q};
}

Fleet::Fleet(lcm::LCM& lcm, const Scenario& scenario, const std::vector<FleetArm>& arms,
             const FleetOptions& options)
    : lcm_(lcm) {
  Scenario s = scenario;
  s.clock = Clock::kLockstep;
  for (std::size_t i = 0; i < arms.size(); ++i) {
    const FleetArm& a = arms[i];
    const std::string prefix = a.prefix.empty() ? fleet_prefix(s, static_cast<int>(i)) : a.prefix;
    const std::int64_t base =
        options.base_sender_id > 0 ? options.base_sender_id + 10 * static_cast<std::int64_t>(i) : 0;
    try {
      controller::ControllerNodeOptions copt;
      copt.sender_id = base > 0 ? base + 1 : 0;
      copt.log = options.log;
      copt = controller_options(s, copt);
      copt.prefix = prefix;
      if (!a.set_point.empty()) copt.set_point = a.set_point;
      controllers_.push_back(
          std::make_unique<controller::ControllerNode>(lcm, s.robot_description, copt));
      if (options.planners) {
        planner::PlannerNodeOptions nopt;
        nopt.sender_id = base > 0 ? base + 2 : 0;
        nopt.log = options.log;
        nopt = planner_options(s, nopt);
        nopt.prefix = prefix;
        planners_.push_back(std::make_unique<planner::PlannerNode>(lcm, s.robot_description, nopt));
      }
      plant::PlantNodeOptions popt;
      popt.sender_id = base > 0 ? base + 3 : 0;
      popt.log_refusals = options.log;
      popt.resend_interval = 1.0;  // one process: a slow poll is not a lost state
      popt.progress_interval = i == 0 ? options.progress_interval : 0.0;
      popt = plant_node_options(s, popt);
      popt.prefix = prefix;
      if (!a.initial_q.empty()) {
        popt.initial_q = a.initial_q;
        popt.initial_q_origin = "the fleet arm's initial_q";
      }
      plants_.push_back(
          std::make_unique<plant::PlantNode>(lcm, s.robot_description, s.plant, popt));
    } catch (const std::exception& e) {
      throw std::invalid_argument(fmt::format("arm {} ({}): {}", i, prefix, e.what()));
    }
    prefixes_.push_back(prefix);
  }
}

Fleet::~Fleet() = default;

const std::string& Fleet::prefix(int i) const { return prefixes_.at(static_cast<std::size_t>(i)); }

void Fleet::request_stop() {
  for (auto& p : plants_) p->request_stop();
}

std::int64_t Fleet::total_steps() const {
  std::int64_t n = 0;
  for (const auto& p : plants_) n += p->summary().steps;
  return n;
}

int Fleet::run() {
  for (auto& p : plants_) {
    if (!p->begin_lockstep()) return 3;
  }
  std::vector<bool> done(plants_.size(), false);
  int rc = 0;
  for (;;) {
    std::size_t active = 0;
    std::size_t stepped = 0;
    for (std::size_t i = 0; i < plants_.size(); ++i) {
      if (done[i]) continue;
      switch (plants_[i]->poll_lockstep()) {
        case plant::PlantNode::LockstepPoll::kFailed:
          rc = 3;
          done[i] = true;
          break;
        case plant::PlantNode::LockstepPoll::kDone:
          done[i] = true;
          break;
        case plant::PlantNode::LockstepPoll::kStepped:
          ++stepped;
          ++active;
          break;
        case plant::PlantNode::LockstepPoll::kWaiting:
          ++active;
          break;
      }
    }
    if (rc != 0) {
      request_stop();
      break;
    }
    if (active == 0) break;
    // Deliver everything queued: the states just published reach their controllers, whose
    // commands (queued by those handlers) reach the plants in the same pass.
    int handled = 0;
    while (lcm_.handleTimeout(0) > 0) ++handled;
    if (stepped == 0 && handled == 0 && lcm_.handleTimeout(kIdleWaitMs) < 0) {
      fmt::print(stderr, "fleet: error: LCM handle failed\n");
      rc = 3;
      break;
    }
  }
  const int limit = kMaxDrainPerArm * static_cast<int>(plants_.size());
  for (int k = 0; k < limit && lcm_.handleTimeout(0) > 0; ++k) {
  }
  return rc;
}

}  // namespace arm::launch
