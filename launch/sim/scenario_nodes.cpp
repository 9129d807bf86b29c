#include "scenario_nodes.hpp"

#include <fmt/format.h>

namespace arm::launch {

controller::ControllerNodeOptions controller_options(const Scenario& s,
                                                     controller::ControllerNodeOptions base) {
  controller::ControllerNodeOptions opt = std::move(base);
  opt.prefix = s.prefix;
  if (s.clock) {
    opt.clock = *s.clock == Clock::kLockstep ? controller::ControllerClock::kLockstep
                                             : controller::ControllerClock::kRealtime;
  }
  opt.dt = s.plant.dt;
  // The controller: section is the controller's configuration (its defaults where absent).
  static_cast<controller::ControllerConfig&>(opt) = s.controller;
  opt.schedule.clear();
  for (const auto& e : s.events) {
    controller::ScheduledEvent ev;
    switch (e.kind) {
      case ScenarioEvent::Kind::kSetPoint:
        ev.kind = controller::ScheduledEvent::Kind::kSetPoint;
        break;
      case ScenarioEvent::Kind::kObjective:
        ev.kind = controller::ScheduledEvent::Kind::kObjective;
        break;
      case ScenarioEvent::Kind::kSelect:
        ev.kind = controller::ScheduledEvent::Kind::kSelect;
        break;
      case ScenarioEvent::Kind::kTask:     // the planner's (planner_options)
      case ScenarioEvent::Kind::kPayload:  // the plant's (plant_node_options)
        continue;
    }
    ev.objective = e.objective;
    ev.at = e.at;
    ev.law = e.law;
    ev.parameters = e.gains;
    ev.set_point = e.set_point;
    ev.origin = fmt::format("{}: {}", s.file, e.key);
    opt.schedule.push_back(std::move(ev));
  }
  return opt;
}

planner::PlannerNodeOptions planner_options(const Scenario& s, planner::PlannerNodeOptions base) {
  planner::PlannerNodeOptions opt = std::move(base);
  opt.prefix = s.prefix;
  // The planner: section is the planner's configuration (its defaults where absent).
  static_cast<planner::PlannerConfig&>(opt) = s.planner;
  opt.tasks.clear();
  for (const auto& e : s.events) {
    if (e.kind != ScenarioEvent::Kind::kTask) continue;
    opt.tasks.push_back({e.at, *e.objective, fmt::format("{}: {}", s.file, e.key)});
  }
  return opt;
}

plant::PlantNodeOptions plant_node_options(const Scenario& s, plant::PlantNodeOptions base) {
  plant::PlantNodeOptions opt = std::move(base);
  opt.prefix = s.prefix;
  if (s.clock) {
    opt.clock =
        *s.clock == Clock::kLockstep ? plant::ClockMode::kLockstep : plant::ClockMode::kRealtime;
  }
  if (s.duration > 0.0) opt.duration = s.duration;
  opt.initial_q = s.initial_q;
  opt.initial_q_origin = fmt::format("{}: initial_q", s.file);
  opt.max_command_age = s.plant.max_command_age;  // the plant section's (its command gate)
  opt.payloads.clear();
  for (const auto& e : s.events) {
    if (e.kind != ScenarioEvent::Kind::kPayload) continue;
    plant::PayloadEvent p;
    p.at = e.at;
    p.mass = e.payload_mass;
    p.com = Eigen::Vector3d(e.payload_com[0], e.payload_com[1], e.payload_com[2]);
    p.origin = fmt::format("{}: {}", s.file, e.key);
    opt.payloads.push_back(std::move(p));
  }
  opt.obstacle_events = plant_obstacle_events(s);
  return opt;
}

}  // namespace arm::launch
