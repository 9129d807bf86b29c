// The planner's part of a scenario file, read by the planner itself (arm-planner --scenario):
// the common part (arm/config/scenario_file.hpp), its `planner:` section (planner_config.hpp)
// and its task events. launch/sim's planner_options(Scenario) gives the same options from a
// loaded Scenario.
#pragma once

#include "arm/config/scenario_file.hpp"
#include "arm/controller/registry.hpp"
#include "planner_core.hpp"

namespace arm::planner {

/// The laws a scenario file may name: default_registry() plus its controller.plugins' laws
/// (loaded now; null when it names none).
std::shared_ptr<const controller::Registry> scenario_laws(const config::ScenarioFile& f);

/// `base` with the file's prefix, the planner: section (the whole PlannerConfig; its defaults
/// where a key is absent; laws checked in `laws` on the file's robot with control period `dt`
/// [s], the plant's) and the task events, in time order (stable), origin "<file>: events[i]".
/// Throws model::ModelError naming file and key.
PlannerNodeOptions planner_options_from(const config::ScenarioFile& f,
                                        const controller::Registry& laws, double dt,
                                        PlannerNodeOptions base = {});

}  // namespace arm::planner
