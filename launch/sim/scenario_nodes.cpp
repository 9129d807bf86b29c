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
  opt.law = s.controller.law;
  opt.parameters = s.controller.gains;
  if (s.controller.state_timeout) opt.state_timeout = *s.controller.state_timeout;
  if (s.controller.max_torque_jump) opt.max_torque_jump = *s.controller.max_torque_jump;
  if (s.controller.status_period) opt.status_period = *s.controller.status_period;
  opt.set_point = s.controller.set_point;
  opt.schedule.clear();
  for (const auto& e : s.events) {
    controller::ScheduledEvent ev;
    ev.kind = e.kind == ScenarioEvent::Kind::kSetPoint ? controller::ScheduledEvent::Kind::kSetPoint
                                                       : controller::ScheduledEvent::Kind::kSelect;
    ev.at = e.at;
    ev.law = e.law;
    ev.parameters = e.gains;
    ev.set_point = e.set_point;
    ev.origin = fmt::format("{}: {}", s.file, e.key);
    opt.schedule.push_back(std::move(ev));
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
  return opt;
}

}  // namespace arm::launch
