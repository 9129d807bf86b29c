// A scenario's settings as the nodes' options: shared by arm-plant, arm-controller and arm-sim,
// so the three run a scenario the same way.
#pragma once

#include "arm/launch/scenario.hpp"
#include "controller_node.hpp"
#include "planner_node.hpp"
#include "plant_node.hpp"

namespace arm::launch {

/// `base` with the scenario's prefix, clock, dt (the plant's, the control period), its
/// controller: section (the whole ControllerConfig, defaults where a key is absent) and the
/// timed events (origin "file: events[i]").
controller::ControllerNodeOptions controller_options(const Scenario& s,
                                                     controller::ControllerNodeOptions base = {});
/// `base` with the scenario's prefix, its planner: section (the whole PlannerConfig, defaults
/// where a key is absent) and the task events.
planner::PlannerNodeOptions planner_options(const Scenario& s,
                                            planner::PlannerNodeOptions base = {});
/// prefix, clock, duration, initial_q, plant.max_command_age, the payload events and the obstacle
/// events after t = 0 (plant_obstacle_events; the rest of `base` is kept).
plant::PlantNodeOptions plant_node_options(const Scenario& s, plant::PlantNodeOptions base = {});

}  // namespace arm::launch
