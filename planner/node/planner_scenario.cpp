#include "planner_scenario.hpp"

#include <algorithm>
#include <utility>

#include "arm/controller/gains_reading.hpp"
#include "arm/planner/objective_file.hpp"

namespace arm::planner {

std::shared_ptr<const controller::Registry> scenario_laws(const config::ScenarioFile& f) {
  if (!f.has("controller") || !f.section("controller").has("plugins")) return nullptr;
  return controller::read_plugins(f.section("controller").child("plugins")).registry;
}

PlannerNodeOptions planner_options_from(const config::ScenarioFile& f,
                                        const controller::Registry& laws, double dt,
                                        PlannerNodeOptions base) {
  PlannerNodeOptions opt = std::move(base);
  const model::Model& robot = f.robot_description.model;
  opt.prefix = f.prefix;
  static_cast<PlannerConfig&>(opt) =
      f.has("planner") ? read_planner_config(f.section("planner"), laws, robot, dt)
                       : PlannerConfig{};
  opt.tasks.clear();
  for (const config::TimedEntry& t : f.events) {
    if (t.kind != "task") continue;
    // ids by position in the file, as load_scenario gives them
    opt.tasks.push_back({t.at,
                         read_objective(t.value, robot, static_cast<std::int64_t>(t.index) + 1),
                         f.origin(t)});
  }
  std::stable_sort(opt.tasks.begin(), opt.tasks.end(),
                   [](const ScheduledTask& a, const ScheduledTask& b) { return a.at < b.at; });
  return opt;
}

}  // namespace arm::planner
