// PlannerConfig: what the planner is configured with, one definition for every source. A
// scenario's `planner:` section is read into it (read_planner_config), arm-planner's flags are
// mapped onto it (arm_planner_main.cpp), and PlannerNodeOptions (planner_core.hpp) is it plus
// what the node is told at start (the scenario's prefix and tasks, the session, the key).
//
//   const PlannerConfig c = read_planner_config(doc.child("planner"), laws, robot, dt);
//   c.validate();   // throws std::invalid_argument naming the key ("planner.resend_period")
#pragma once

#include <functional>
#include <string>

#include "arm/controller/control_law.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/model.hpp"
#include "supervisor.hpp"

namespace arm::model {
struct YamlAt;  // arm/model/yaml_reading.hpp
}  // namespace arm::model

namespace arm::planner {

struct PlannerConfig {
  /// `law`, `gains`: the law selected for an executed objective, and its gains
  std::string gradient_law = "gradient";
  controller::ParameterValues gradient_gains;
  /// `tracking_law`, `tracking_gains`: the law selected for an executed OMPL plan, and its gains
  std::string tracking_law = "computed_torque";
  controller::ParameterValues tracking_gains;
  /// [rad/s^2] `acceleration_limit`: joint acceleration limit of OMPL trajectories (robot files
  /// carry none); 0 = the motion library's default (5 rad/s^2, assumed); >= 0
  double acceleration_limit = 0.0;
  /// [s] `knot_interval`: a knot every knot_interval along an executed OMPL plan
  /// (MotionPlannerOptions::knot_interval, densify()); 0 = knots only at the phase boundaries.
  /// The same profile, a larger ARM_REFERENCE (180 bytes a knot for 7 joints); >= 0
  double knot_interval = 0.0;
  /// [s] `resend_period`: state time between re-sends of the objective; 0 = never; >= 0
  double resend_period = 1.0;
  /// [s] `trajectory_lead`: how far ahead of the present a new plan is spliced into a running
  /// trajectory (a fresh trajectory starts when the controller receives it: start_utime 0,
  /// since planning takes wall time while a lockstep simulation in other processes runs on); >= 0
  double trajectory_lead = 0.1;
  /// `supervisor: {planner, params, time_limit, handback_distance, settle_time, max_attempts,
  /// tracking_hold, reselect_period, reselects}`: on when the key is present (off by default);
  /// the meaning and range of each in supervisor.hpp
  SupervisorOptions supervisor;

  /// How an error names a field: from its key ("supervisor.time_limit") to the words in the
  /// message; the default names the scenario key ("planner.supervisor.time_limit").
  using KeyName = std::function<std::string(const std::string& key)>;

  /// Throws std::invalid_argument "<name(key)>: <reason>" for the first field out of its range.
  /// The laws and gains are checked on the robot where they are read (read_planner_config).
  void validate(const KeyName& name = {}) const;
};

/// Reads a scenario's `planner:` section `at`. Absent keys keep the defaults above. Both laws
/// must be in `laws` (the scenario's: the built-in ones and controller.plugins') and their gains
/// must configure on `robot` with control period `dt` [s]. Throws model::ModelError
/// "<file>: key '<at.key>.<key>': <reason>" for an unknown key, a wrong type, a value out of
/// range or a law that refuses.
PlannerConfig read_planner_config(const model::YamlAt& at, const controller::Registry& laws,
                                  const model::Model& robot, double dt);

}  // namespace arm::planner
