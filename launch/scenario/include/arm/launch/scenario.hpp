// Scenario files: one YAML file that says what to run (robot, plant options, clock, duration,
// initial state, the controller's law and gains, a timed script of events) and what the run must
// show (expect:). Pure: no bus. The nodes, arm-sim, arm-scenario and the launcher all read a
// scenario through load_scenario(), so a file that one accepts every one accepts.
//
//   const arm::launch::Scenario s = arm::launch::load_scenario("launch/scenarios/x.yaml");
//
// Every error is an arm::launch::ScenarioError whose text names the file, the key and the reason:
//   x.yaml: key 'controller.gains.kq': law 'pd_gravity' has no parameter 'kq'; its parameters: kp,
//   kd
#pragma once

#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "arm/config/scenario_file.hpp"
#include "arm/controller/certificate.hpp"
#include "arm/controller/certificate_guard.hpp"
#include "arm/controller/control_law.hpp"
#include "arm/controller/gains_reading.hpp"
#include "arm/controller/registry.hpp"
#include "arm/controller/stall_detector.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/plant_options.hpp"
#include "arm/task/objective.hpp"
#include "controller_config.hpp"
#include "planner_config.hpp"
#include "plant_core.hpp"

namespace arm::launch {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Clock = config::Clock;  // arm/config/scenario_file.hpp

/// A timed event of the script: at `at` seconds of state time, select a law, change the set
/// point, or give the task-encoding laws a new objective (planner/io/objective_file.hpp has the
/// format); the controller applies these itself (so lockstep runs repeat bit for bit). Or give
/// the planner a task (kTask): an objective it publishes and selects the gradient law for, as
/// for a PLANNER_REQUEST of method "objective", and which its supervisor (if on) watches. Or
/// change the plant's payload (kPayload): a point mass on the last body, which the plant applies
/// itself at the first step from a state at or after `at` (Plant::set_payload).
struct ScenarioEvent {
  enum class Kind { kSelect, kSetPoint, kObjective, kTask, kPayload };
  Kind kind = Kind::kSelect;
  double at = 0.0;  ///< [s] state time (sim time)
  std::string law;  ///< kSelect: registry name
  controller::ParameterValues gains;
  std::vector<double> set_point;                     ///< kSetPoint: [rad], one per joint
  std::shared_ptr<const task::Objective> objective;  ///< kObjective, kTask: validated
  std::string key;                                   ///< "events[2]", for messages
  std::vector<double> payload_com;                   ///< kPayload: [m] x, y, z (last body)
  double payload_mass = 0.0;                         ///< kPayload: [kg]
};

/// The `controller:` section: the controller's own configuration, read by the controller's
/// reader (controller/node/controller_config.hpp: read_controller_config, every key and its
/// range). Absent keys keep the controller's defaults.
using ControllerSection = controller::ControllerConfig;

/// The `planner:` section (arm-planner): the planner's own configuration, read by the planner's
/// reader (planner/node/planner_config.hpp: read_planner_config, every key and its range). Absent
/// keys keep the planner's defaults; `supervisor:` present turns the supervisor on.
using PlannerSection = planner::PlannerConfig;

/// One expected law change, seen in the commands: the first command of `law` answers a state
/// whose sim time is in [at, at + window]; without `at` (NaN), at any time (a supervisor's
/// hand-overs, whose times the run decides).
struct ExpectedSwap {
  double at = std::numeric_limits<double>::quiet_NaN();  ///< [s]
  std::string law;
};

/// A time window of the run [s]; `to` < 0 means the end.
struct Window {
  double from = 0.0;
  double to = -1.0;
  double tolerance = 0.0;  ///< lyapunov_non_increasing: allowed rise of V per step, times V(from)
};

/// `parameter_error_falls`: on PARAMETER_ESTIMATE, the largest error norm after `after` [s] is
/// P; the last report's error norm must be at most `factor` times P (and P > 0: there are
/// reports with a truth after `after`).
struct ParameterErrorFall {
  double after = 0.0;   ///< [s] sim time, e.g. the payload event's
  double factor = 0.5;  ///< [-] in (0, 1)
};

/// What one law's Lyapunov certificate must do in the run (lyapunov_report_t on
/// <prefix>/LYAPUNOV): at most `violations_max` CERT_VIOLATED reports, or (`expect_violation`)
/// at least one, the first at or after `violation_after` and, if given, at or before
/// `violation_before`: a failure the paper predicts (e.g. high-gain flexible joints,
/// Koditschek (1987), eq. 34). Exactly one of the two is set.
struct CertificateRule {
  std::optional<long> violations_max;
  std::optional<double> violation_after;   ///< [s] sim time
  std::optional<double> violation_before;  ///< [s] sim time; absent: any time after
  std::string key;                         ///< "expect.certificate", for messages
};

/// `expect.certificate`: a rule for every law in force that has none of its own (`every`), and
/// rules by law name (`certificate: {violations_max: 0, computed_torque: {violations_max: 5}}`).
struct CertificateExpectation {
  std::optional<CertificateRule> every;
  std::vector<std::pair<std::string, CertificateRule>> laws;  ///< in file order
};

/// The `expect:` section: what the end-to-end test (and the launcher's summary) checks in the
/// log. Every check is optional; reaching the scenario's duration is always checked.
struct Expectations {
  std::optional<double> final_error_below;  ///< [rad] |q - q_set| at the last state (2-norm)
  std::optional<double> final_speed_below;  ///< [rad/s] |qd| at the last state
  std::optional<double> peak_torque_below;  ///< [N m] largest |tau_applied| of any joint
  std::optional<double> peak_torque_above;  ///< [N m] the same, from below (saturation shown)
  std::optional<double> final_error_above;  ///< [rad] the run must NOT converge (a liability)
  std::optional<long> max_refusals;         ///< refusal_t messages plus refused selections
  /// Up to this many watchdog trips of the plant are accepted if each is left by a re-arm (the
  /// last state is out of the fallback): for runs on the wall clock whose subject is not the
  /// scheduling, where a node that is not scheduled for the watchdog's timeout trips it as
  /// designed. With it, the commands the re-arm rule refuses are not counted in max_refusals,
  /// and LYAPUNOV reports on states in the fallback (a trip's, or the start-up one, which a busy
  /// machine can make last a few steps) or in the stall before a trip are left out of the
  /// Lyapunov checks (the law is not in force there). Absent: no trip check, every refusal counts.
  std::optional<long> recoverable_watchdog_trips;
  std::optional<std::vector<ExpectedSwap>> swaps;  ///< exactly these law changes, in order
  /// [s] 0 (lockstep): a swap is on the first state at or after its time (one step of slack);
  /// > 0 (realtime): within this much of its time, either side
  double swap_window = 0.0;
  std::optional<Window> lyapunov_non_increasing;
  std::optional<Window> certified;  ///< every LYAPUNOV report in the window is CERT_CERTIFIED
  /// [m | rad] the last objective's goal error at the last state (task goals: |y - y_d|)
  std::optional<double> final_goal_error_below;
  /// exactly these stall events, in order, by reason ("local_minimum", "singularity",
  /// "no_progress")
  std::optional<std::vector<std::string>> stalls;
  /// exactly these supervisor decisions (supervisor_event_t on <prefix>/SUPERVISOR), in order,
  /// by name ("task", "stall_planned", "plan_failed", "near_goal", "stall_ignored")
  std::optional<std::vector<std::string>> supervisor;
  std::optional<ParameterErrorFall> parameter_error_falls;
  std::optional<CertificateExpectation> certificate;  ///< one check per rule
  [[nodiscard]] int count() const;
};

struct Scenario {
  std::string file;  ///< as given
  std::string name;  ///< `name:` or the file's stem
  std::string description;
  std::string cites;  ///< `cites:`, what it demonstrates, e.g. "Koditschek (1987), sec. 2.2, eq. 3"
  std::string robot;  ///< as written (a shipped name, a robot .yaml path or a bare .urdf path)
  model::RobotDescription robot_description;
  std::string prefix;             ///< channel prefix; "" = the robot's name
  std::optional<Clock> clock;     ///< absent: the program's default (the launcher: lockstep)
  double duration = 0.0;          ///< [s] sim time; 0 = not given (until stopped)
  std::vector<double> initial_q;  ///< [rad]; empty = 0 clamped into the joint ranges
  bool has_plant_section = false;
  plant::PlantOptions plant;
  /// The laws the scenario may name are controller.registry's: default_registry() plus
  /// controller.plugins' laws (laws() gives them).
  ControllerSection controller;
  PlannerSection planner;
  std::vector<ScenarioEvent> events;  ///< in time order (stable)
  Expectations expect;

  [[nodiscard]] int dof() const { return robot_description.model.dof(); }
  [[nodiscard]] const controller::Registry& laws() const;
  [[nodiscard]] const std::string& channel_prefix() const;
  /// The set point in force at the end: the last set_point event, else controller.set_point,
  /// else initial_q (empty if none of them is given).
  [[nodiscard]] std::vector<double> final_set_point() const;
  /// The objective in force at the end (the last objective event), or null.
  [[nodiscard]] std::shared_ptr<const task::Objective> final_objective() const;
};

/// Loads and validates a scenario. `robots_dir` is searched first for a shipped robot name (see
/// model::robot_search_path); a robot given as a .yaml or bare .urdf path (model::load_robot) is
/// relative to the scenario's folder.
/// `robot_override` (a command line's --robot) replaces the file's robot: key, which may then be
/// absent. Laws and gains are checked against the controller library's registry and configured
/// on the robot's model, so a scenario that loads also starts.
Scenario load_scenario(const std::string& file, const std::string& robots_dir = "",
                       const std::string& robot_override = "");

/// The plant's obstacle changes after t = 0: one per objective or task event after the start, in
/// time order (plant::obstacle_schedule; `plant.contact.obstacles` holds those in force at
/// t = 0), for PlantCoreOptions::obstacle_events.
std::vector<plant::ObstacleEvent> plant_obstacle_events(const Scenario& s);

/// Parses "name=value" / "name[j]=value" gains as the command lines take them
/// (arm/controller/gains_reading.hpp).
using controller::parse_gain;

}  // namespace arm::launch
