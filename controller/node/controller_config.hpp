// ControllerConfig: what the controller is configured with, one definition for every source.
// A scenario's `controller:` section is read into it (read_controller_config), arm-controller's
// flags are mapped onto it (arm_controller_main.cpp), and ControllerNodeOptions
// (controller_options.hpp) is it plus what the node is told at start (transport, clock, session,
// the scenario's prefix, control period and timed events).
//
//   const ControllerConfig c = read_controller_config(doc.child("controller"), robot, dt);
//   c.validate(robot);   // throws std::invalid_argument naming the key ("controller.rest.speed")
//
// The YAML key of each field is in its comment; a flag is "--" and the key with '.' and '_' as
// '-' ("rest.speed": --rest-speed), except `gains` (--gain) and `plugins` (--plugin).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/certificate.hpp"
#include "arm/controller/certificate_guard.hpp"
#include "arm/controller/control_law.hpp"
#include "arm/controller/lyapunov_monitor.hpp"
#include "arm/controller/registry.hpp"
#include "arm/controller/stall_detector.hpp"
#include "arm/model/model.hpp"

namespace arm::model {
struct YamlAt;  // arm/model/yaml_reading.hpp
}  // namespace arm::model

namespace arm::controller {

/// A wrong model for the controller (`model_error:`): the robot file's inertial parameters times
/// `scale` (all ten of every body), then a point mass `payload_mass` at `payload_com` (the last
/// body's frame) added to the last body. The default is no error (parameter_estimate_wire.hpp
/// applies it: controller_belief).
struct ModelError {
  Eigen::Vector3d payload_com = Eigen::Vector3d::Zero();  ///< [m] `payload_com`, |.| <= 2
  double payload_mass = 0.0;                              ///< [kg] `payload_mass`, >= 0
  double scale = 1.0;                                     ///< [-] `scale`, in (0, 100]
  [[nodiscard]] bool none() const { return payload_mass == 0.0 && scale == 1.0; }
};

struct ControllerConfig {
  /// `plugins`: control-law plugin files (arm/controller/plugin.hpp), relative ones resolved
  /// against the scenario's folder; `registry` holds their laws
  std::vector<std::string> plugins;
  /// The laws `law`, the schedule and CONTROLLER_SELECT may name: null = default_registry();
  /// with plugins, default_registry() plus their laws (plugin_loader.hpp); the certificate
  /// guard's law too.
  std::shared_ptr<const Registry> registry;
  std::string law;             ///< `law`: the initial law ("" = none: answer with armed = false)
  ParameterValues parameters;  ///< `gains`: its parameters
  double state_timeout = 0.1;  ///< [s] `state_timeout`: wall time without a state before
                               ///< commanding stops (realtime); > 0
  /// [states] `max_state_jump`: a state seq more than this above the newest of a live plant
  /// session waits for a follow-up before it is taken (messages::LiveSequence, rule 4); >= 1
  std::int64_t max_state_jump = 1000;
  /// [N m] `max_torque_jump`: per joint, on a swap; > 0 (inf: no bound)
  double max_torque_jump = 10.0;
  double status_period = 0.1;      ///< [s] `status_period`: of state time (lockstep: sim); > 0
  int lyapunov_every = 1;          ///< [cycles] `lyapunov_every`: LYAPUNOV every N-th; >= 1
  double envelope_domain = 1.0;    ///< [rad, rad/s] `envelope_domain`: radius of the domain a
                                   ///< law's envelope needs; > 0
  double disturbance_bound = 0.0;  ///< [rad/s^2] `disturbance_bound`: |d| assumed by sec.
                                   ///< 2.2.2's envelope; >= 0
  /// [rad] `set_point`: reference when none was received, one per joint; empty = first q
  std::vector<double> set_point;
  /// `stall: {velocity, gradient, task_gradient, sigma, goal_tolerance, dwell}`: when a
  /// task-encoding law's rest is a stall (sec. 4.2.2; each > 0)
  StallOptions stall;
  /// [s] `stall.resend_period`: state time between re-sends of a stall event (same seq) while
  /// the arm stays at the stall, so that a receiver that lost the datagram still gets it;
  /// 0 = send once
  double stall_resend_period = 1.0;
  /// the certificate check's tolerances and floors; `lyapunov_floor` is absolute_floor [V's
  /// unit], >= 0
  LyapunovMonitorOptions lyapunov_monitor;
  /// `rest: {speed, dwell, tolerance}`: when a set-point law's arm is at rest away from its set
  /// point (CERT_VIOLATED); the thresholds and why the defaults are right are in
  /// certificate.hpp (each > 0)
  RestDetectorOptions rest;
  /// `model_error`: the controller's model is the robot file's with this error
  /// (controller_belief); the truth on PARAMETER_ESTIMATE stays the robot file's plus the
  /// plant's announced payload
  ModelError model_error;
  /// `guard`: the certificate guard (off when empty; certificate_guard.hpp): when the active
  /// law's LYAPUNOV reports trip it, the node holds the arm at the state's q with the guard law,
  /// swapped in through the LawSwitch, and says why in its status.
  std::optional<CertificateGuardOptions> guard;

  /// How an error names a field: from its key ("rest.speed") to the words in the message. The
  /// default names the scenario key ("controller.rest.speed"); arm-controller names the flag
  /// for a value from the command line and the file's key for one from a scenario.
  using KeyName = std::function<std::string(const std::string& key)>;

  /// Throws std::invalid_argument "<name(key)>: <reason>" for the first field out of its range
  /// (the ranges in the fields' comments; set_point sized for `robot`, every number finite).
  /// The law, its gains and the guard are checked where they are configured (initial_requests,
  /// certificate_guard_problem), on the robot and control period of the run.
  void validate(const model::Model& robot, const KeyName& name = {}) const;
};

/// The registry `c` names: `c.registry`, or default_registry() when it is null.
const Registry& registry_of(const ControllerConfig& c);

/// Reads a scenario's `controller:` section `at` (a mapping; the YAML file's path is `at.file`).
/// Absent keys keep the defaults above. The plugins are loaded now (relative paths from the
/// file's folder) so that the law and gains after them are checked with their laws; the law
/// must be known and its gains must configure on `robot` with control period `dt` [s]; the
/// guard is checked the same way. Throws model::ModelError "<file>: key '<at.key>.<key>':
/// <reason>" for an unknown key, a wrong type, a value out of range (validate()'s rules), a
/// plugin that does not load or a law that refuses.
ControllerConfig read_controller_config(const model::YamlAt& at, const model::Model& robot,
                                        double dt);

/// A scenario's `select:` event (`{law: NAME, gains: {...}}`): the law, which `registry` must
/// know, and its gains, which must configure on `robot` with control period `dt` [s]. Throws
/// model::ModelError naming file and key.
struct SelectEvent {
  std::string law;
  ParameterValues gains;
};
SelectEvent read_select_event(const model::YamlAt& at, const Registry& registry,
                              const model::Model& robot, double dt);

}  // namespace arm::controller
