// The plant's part of a scenario file, read by the plant node itself (arm-plant --scenario): the
// common part (arm/config/scenario_file.hpp), the `plant:` section (the plant library's
// load_plant_options), `initial_q` and the payload events. launch/sim's
// plant_node_options(Scenario) gives the same options from a loaded Scenario, whose loader reads
// these keys with the functions below.
#pragma once

#include <string>
#include <vector>

#include "arm/config/scenario_file.hpp"
#include "arm/plant/plant_options.hpp"
#include "arm/task/objective.hpp"
#include "plant_core.hpp"
#include "plant_node.hpp"

namespace arm::plant {

/// The `plant:` section (load_plant_options; the defaults without one). A bare URDF's joints
/// are ideal torque sources (no motor data): the motor layer is off unless the section asks for
/// it (then the plant refuses, naming the joint).
PlantOptions read_plant_section(const config::ScenarioFile& f);

/// `initial_q`: one number per joint of `robot` [rad or m], each within its joint's range.
/// Throws model::ModelError naming file and key ("x.yaml: key 'initial_q[1]': 4 rad is outside
/// joint 'joint2''s range [-3.14, 3.14]").
std::vector<double> read_initial_q(const model::YamlAt& at, const model::Model& robot);

/// A `payload:` event (`{mass: KG, com: [x, y, z]}`, com default 0): mass in [0, 10 x the
/// robot's total link mass] (Plant::max_payload_mass), com finite and within kMaxPayloadOffset of
/// the last body's origin. Throws model::ModelError naming file and key.
PayloadEvent read_payload_event(const config::ScenarioFile& f, const config::TimedEntry& e);

/// An objective or task event of a scenario, for the plant's world.
struct TimedObjective {
  double at = 0.0;                             ///< [s] sim time
  const task::Objective* objective = nullptr;  ///< not null
  std::string origin;                          ///< "x.yaml: events[1]"
};

/// The plant's world over a scenario: the obstacles in force at t = 0 (those of the last
/// objective or task event at t <= 0, in time order, the file's order among equal times;
/// PlantOptions::contact.obstacles) and one ObstacleEvent for each later event
/// (PlantCoreOptions::obstacle_events), as the controller and the planner change their
/// objective then (plant/README.md, "Contact").
struct ObstacleSchedule {
  std::vector<ContactObstacle> initial;
  std::vector<ObstacleEvent> later;
};
ObstacleSchedule obstacle_schedule(std::vector<TimedObjective> events);

/// obstacle_schedule of a scenario file's objective and task events (objective ids from their
/// place in the file, as launch/scenario numbers them). Throws model::ModelError naming file and
/// key for an objective that does not read.
ObstacleSchedule read_obstacle_schedule(const config::ScenarioFile& f);

/// `base` with the file's prefix, clock and duration (when given), initial_q (origin
/// "<file>: initial_q"), plant.max_command_age, the payload events in time order (stable) and
/// the obstacle events after t = 0 (read_obstacle_schedule's `later`).
PlantNodeOptions plant_node_options_from(const config::ScenarioFile& f, const PlantOptions& plant,
                                         PlantNodeOptions base = {});

}  // namespace arm::plant
