// What the plant simulates: step length, which actuator parts are on, sensor effects, and the
// watchdog's fallback gains. Read from the `plant:` section of a scenario file.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "arm/model/model.hpp"

namespace arm::plant {

struct SensorOptions {
  int delay_steps = 0;                ///< measurement delay [steps]
  double joint_encoder_counts = 0.0;  ///< joint encoder counts per revolution; 0: no quantization
  double motor_encoder_counts = 0.0;  ///< motor encoder counts per revolution; 0: none
  double q_noise = 0.0;               ///< std dev of additive noise on q [rad]
  double qd_noise = 0.0;              ///< on qd [rad/s]
  double tau_noise = 0.0;             ///< on tau_measured [N m]
  std::uint64_t seed = 1;             ///< noise generator seed
};

struct FallbackOptions {
  double kp = 0.0;      ///< [N m / rad] stiffness about the held position (0: pure damping)
  double kd = 0.0;      ///< [N m s / rad] damping
  bool gravity = true;  ///< add the model's k(q)
};

/// A fixed obstacle of the plant's world: a primitive shape at a pose in the base frame (a
/// scenario's objective and task obstacles, obstacle_t's convention).
struct ContactObstacle {
  int id = 0;        ///< obstacle_t.id, reported with each contact on it
  std::string name;  ///< label for messages ("" allowed)
  /// Box: full sides; cylinder: radius and full length along its z; sphere: radius [m].
  /// shape.origin: the obstacle frame (origin at its centroid) in the base frame.
  model::Shape shape;
};

/// Contact of the links with the obstacles and with each other (plant/README.md, "Contact"):
/// Bullet's collision detection at the step's start, each contact a unilateral velocity row
/// in the plant's joint-space solve (Stewart and Trinkle 1996), optionally with Coulomb friction.
struct ContactOptions {
  bool enabled = true;  ///< plant.contact (or plant.contact.enabled); false: links pass through
  bool self_collision = true;  ///< non-adjacent links collide with each other and the base shapes
  /// [m] contacts are set up when two shapes are closer than this (speculative rows: a point
  /// approaching at up to distance / dt is stopped at the surface, not after it)
  double distance = 0.005;
  /// [m] penetration allowed without correction (overlap below it is left alone, so a link
  /// resting on a surface does not jitter)
  double slop = 1e-4;
  /// fraction of the penetration beyond the slop removed per step (Bullet's contact ERP, 0.2)
  double recovery = 0.2;
  /// Coulomb coefficient mu of the links' surfaces (|f_t| <= mu f_n per tangent direction);
  /// 0: frictionless contact
  double friction = 0.5;
  /// the world's fixed obstacles (the scenario's objective and task obstacles)
  std::vector<ContactObstacle> obstacles;
};

/// How the links' smooth rigid-body motion (eq. 15: M(q) q'' + B(q, q') q' + k(q) = tau) is
/// integrated over a step; the transmissions, friction and stops keep their implicit
/// velocity-level solve under either (plant/README.md, "Integrators").
enum class Integrator {
  kSemiImplicitEuler,  ///< "semi_implicit_euler": Bullet's and MuJoCo's default step, order 1
  kRk4,                ///< "rk4": Runge-Kutta(-Nystrom) on the joint-space dynamics, order 4
};

/// The scenario spelling of `integrator` ("semi_implicit_euler", "rk4").
const char* integrator_name(Integrator integrator);

/// The actuator layers are Koditschek (1987)'s: the DC motor (eq. 17), the armature inductance
/// (sec. 3.2.2) and the flexible transmission (eq. 18).
struct PlantOptions {
  double dt = 1e-3;  ///< [s] step of the plant (one command per step)
  /// the rigid-body integrator (plant.integrator); see plant/README.md for the choice of default
  Integrator integrator = Integrator::kSemiImplicitEuler;
  int substeps = 0;          ///< physics sub-steps per dt; 0: one (the transmissions are implicit)
  bool motors = true;        ///< DC motor layer; off: joint torques applied directly
  bool inductance = true;    ///< armature inductance; off: i = (v - K_b w) / R_a
  bool flexible = true;      ///< flexible transmissions where the robot has one
  bool friction = true;      ///< viscous, Coulomb and stiction where the robot has them
  bool saturation = true;    ///< voltage, current and torque limits where the robot has them
  bool gravity = true;       ///< false: gravity off (passive tests)
  bool joint_limits = true;  ///< hard stops at the joints' position limits
  int solver_iterations = 10;  ///< Gauss-Seidel sweeps on the friction and stop rows per step
  SensorOptions sensors;
  FallbackOptions fallback;
  ContactOptions contact;  ///< links against obstacles and each other (plant.contact)
  /// [s] realtime: arm-plant refuses commands answering a state published longer ago than this
  /// (its command gate, not the physics; --max-command-age overrides it); 0 = no limit
  double max_command_age = 0.02;
};

/// Reads a `plant:` mapping from a YAML file; `key` is the dotted path to it (e.g. "plant").
/// Unknown keys, wrong types and out-of-range values are errors naming file, key and reason.
PlantOptions load_plant_options(const std::string& file, const std::string& key);

/// The integrator named `name` ("semi_implicit_euler" or "rk4"); nullopt for any other name.
std::optional<Integrator> parse_integrator(const std::string& name);

}  // namespace arm::plant
