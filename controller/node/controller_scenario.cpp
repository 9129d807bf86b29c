#include "controller_scenario.hpp"

#include <algorithm>
#include <memory>
#include <utility>

#include "arm/planner/objective_file.hpp"

namespace arm::controller {

ControllerNodeOptions controller_options_from(const config::ScenarioFile& f, double dt,
                                              ControllerNodeOptions base) {
  ControllerNodeOptions opt = std::move(base);
  const model::Model& robot = f.robot_description.model;
  opt.prefix = f.prefix;
  if (f.clock) {
    opt.clock = *f.clock == config::Clock::kLockstep ? ControllerClock::kLockstep
                                                     : ControllerClock::kRealtime;
  }
  opt.dt = dt;
  static_cast<ControllerConfig&>(opt) =
      f.has("controller") ? read_controller_config(f.section("controller"), robot, dt)
                          : ControllerConfig{};
  const Registry& laws = registry_of(opt);
  opt.schedule.clear();
  for (const config::TimedEntry& t : f.events) {
    ScheduledEvent ev;
    if (t.kind == "select") {
      ev.kind = ScheduledEvent::Kind::kSelect;
      SelectEvent sel = read_select_event(t.value, laws, robot, dt);
      ev.law = std::move(sel.law);
      ev.parameters = std::move(sel.gains);
    } else if (t.kind == "set_point") {
      ev.kind = ScheduledEvent::Kind::kSetPoint;
      ev.set_point = t.value.joint_vector(robot.dof(), robot.name);
    } else if (t.kind == "objective") {
      ev.kind = ScheduledEvent::Kind::kObjective;
      // ids 1, 2, ... by position in the file, as load_scenario gives them
      ev.objective = std::make_shared<const task::Objective>(
          planner::read_objective(t.value, robot, static_cast<std::int64_t>(t.index) + 1));
    } else {
      continue;  // task: the planner's; payload: the plant's
    }
    ev.at = t.at;
    ev.origin = f.origin(t);
    opt.schedule.push_back(std::move(ev));
  }
  std::stable_sort(opt.schedule.begin(), opt.schedule.end(),
                   [](const ScheduledEvent& a, const ScheduledEvent& b) { return a.at < b.at; });
  return opt;
}

}  // namespace arm::controller
