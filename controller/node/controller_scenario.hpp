// The controller's part of a scenario file, read by the controller itself (arm-controller
// --scenario): the common part (arm/config/scenario_file.hpp), its `controller:` section
// (controller_config.hpp) and its events (select, set_point, objective). launch/sim's
// controller_options(Scenario) gives the same options from a loaded Scenario.
#pragma once

#include "arm/config/scenario_file.hpp"
#include "controller_options.hpp"

namespace arm::controller {

/// `base` with the file's prefix, clock (when given), the control period `dt` [s] (the plant's:
/// plant::load_plant_options(file, "plant").dt), the controller: section (the whole
/// ControllerConfig; its defaults where a key is absent) and the select, set_point and objective
/// events as the schedule, in time order (stable), origin "<file>: events[i]". Throws
/// model::ModelError naming file and key for a bad section or event.
ControllerNodeOptions controller_options_from(const config::ScenarioFile& f, double dt,
                                              ControllerNodeOptions base = {});

}  // namespace arm::controller
