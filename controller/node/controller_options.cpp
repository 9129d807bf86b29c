#include "controller_options.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "arm/controller/registry.hpp"
#include "arm/messages/node_support.hpp"
#include "arm_msgs/controller_select_t.hpp"

namespace arm::controller {

using arm_msgs::controller_select_t;

void check_controller_options(const ControllerNodeOptions& o, const model::Model& robot) {
  o.validate(robot);
  if (!(o.dt > 0.0) || !std::isfinite(o.dt)) {
    throw std::invalid_argument(fmt::format("--dt must be > 0 s, got {}", o.dt));
  }
  if (!messages::valid_channel_prefix(o.prefix)) {
    throw std::invalid_argument(fmt::format(
        "channel prefix '{}' may hold only letters, digits, '_', '-' and inner '/'; pass --prefix",
        o.prefix));
  }
}

std::vector<TimedRequest> initial_requests(const ControllerNodeOptions& o,
                                           const ControlContext& context, const model::Model& robot,
                                           std::int64_t session) {
  const int n = robot.dof();
  const Registry& registry = registry_of(o);
  std::vector<TimedRequest> out;
  if (!o.law.empty()) {
    // Validate now (so a bad --law fails at start with its reason); activation at the first state.
    if (!registry.contains(o.law)) {
      std::string known;
      for (const auto& name : registry.names()) known += (known.empty() ? "" : ", ") + name;
      throw std::invalid_argument(
          fmt::format("unknown law '{}' (--law); known laws: {}", o.law, known));
    }
    auto probe = registry.create(o.law);
    const ConfigureResult c = probe->configure(context, o.parameters);
    if (!c.ok) throw std::invalid_argument(fmt::format("--law {}: {}", o.law, c.reason));
    TimedRequest t;
    t.action = controller_select_t::ACTION_SELECT;
    t.law = o.law;
    t.values = o.parameters;
    t.origin = "--law";
    out.push_back(std::move(t));
  }

  // Scenario events: checked now (a bad event fails at start, naming where it came from), applied
  // at the first state at or after their time.
  for (std::size_t i = 0; i < o.schedule.size(); ++i) {
    const ScheduledEvent& e = o.schedule[i];
    const std::string where = e.origin.empty() ? fmt::format("schedule[{}]", i) : e.origin;
    if (!std::isfinite(e.at) || e.at < 0.0) {
      throw std::invalid_argument(fmt::format(
          "{}: event time must be a finite number of seconds >= 0, got {}", where, e.at));
    }
    TimedRequest t;
    t.apply_utime = std::llround(e.at * 1e6);
    t.sim_clock = true;
    t.sender = session;
    t.request_id = static_cast<std::int64_t>(i) + 1;
    t.origin = where;
    if (e.kind == ScheduledEvent::Kind::kSetPoint) {
      if (static_cast<int>(e.set_point.size()) != n) {
        throw std::invalid_argument(
            fmt::format("{}: set point has {} entries but robot '{}' has {}", where,
                        e.set_point.size(), robot.name, n));
      }
      t.set_point = true;
      t.q = Eigen::Map<const Eigen::VectorXd>(e.set_point.data(), n);
      if (!t.q.allFinite()) {
        throw std::invalid_argument(fmt::format("{}: set point has a non-finite entry", where));
      }
    } else if (e.kind == ScheduledEvent::Kind::kObjective) {
      if (!e.objective) throw std::invalid_argument(fmt::format("{}: no objective", where));
      try {
        task::validate(*e.objective, robot);
      } catch (const task::ObjectiveError& err) {
        throw std::invalid_argument(fmt::format("{}: objective: {}", where, err.what()));
      }
      t.objective = e.objective;
    } else {
      if (!registry.contains(e.law)) {
        throw std::invalid_argument(fmt::format("{}: unknown law '{}'", where, e.law));
      }
      auto probe = registry.create(e.law);
      const ConfigureResult c = probe->configure(context, e.parameters);
      if (!c.ok) throw std::invalid_argument(fmt::format("{}: law {}: {}", where, e.law, c.reason));
      t.action = controller_select_t::ACTION_SELECT;
      t.law = e.law;
      t.values = e.parameters;
    }
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace arm::controller
