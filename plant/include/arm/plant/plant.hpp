// The simulated arm: a Bullet multibody (double precision) with an actuator layer (DC motors,
// armature inductance, flexible or rigid transmissions, friction, saturation) and a sensor layer
// (delay, encoder quantization, reproducible random noise). A pure step: no bus, no clock, no
// threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "arm/model/loaders.hpp"
#include "arm/plant/plant_options.hpp"

namespace arm::plant {

class PlantError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a command's values mean. The codes equal arm_command_t's MODE_* constants.
enum class InputMode : int { kTorque = 1, kVoltage = 2 };

struct Input {
  InputMode mode = InputMode::kTorque;
  /// kTorque: joint-side torque [N m] (through an ideal current amplifier when motors are on);
  /// kVoltage: armature voltage [V] (needs the motor layer). One entry per joint.
  Eigen::VectorXd value;
};

/// Per-joint flag bits; the values equal arm_state_t's JOINT_FLAG_* constants.
namespace joint_flag {
inline constexpr int kVoltageSaturated = 1;
inline constexpr int kCurrentSaturated = 2;
inline constexpr int kTorqueSaturated = 4;
inline constexpr int kAtLowerLimit = 8;
inline constexpr int kAtUpperLimit = 16;
inline constexpr int kVelocityLimit = 32;
}  // namespace joint_flag

/// One joint-space snapshot. Units: [rad], [rad/s], [N m], [V], [A]; motor side is the rotor
/// angle (N times the joint angle for a rigid transmission).
struct Measurement {
  Eigen::VectorXd q, qd;
  Eigen::VectorXd motor_q, motor_qd;
  Eigen::VectorXd tau_measured;     ///< transmission torque acting on the link
  Eigen::VectorXd tau_applied;      ///< joint-side torque delivered after every saturation
  Eigen::VectorXd voltage_applied;  ///< NaN without the motor layer
  Eigen::VectorXd current;          ///< NaN without the motor layer
  Eigen::VectorXi joint_flags;      ///< joint_flag bits
};

/// One contact point of the last step: a link touching an obstacle, the base's shapes or
/// another link (the simulator's truth, not delayed or noisy like a Measurement).
struct Contact {
  enum class Other { kObstacle = 1, kLink = 2, kBase = 3 };
  int link = 0;  ///< body (joint) index of the link the point lies on
  Other other = Other::kObstacle;
  int other_index = -1;  ///< kObstacle: the obstacle's id; kLink: its body index; kBase: -1
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] on the link's surface, base frame
  /// unit, base frame: from what the link touches towards the link (the normal force's direction)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double depth = 0.0;         ///< [m] penetration of the two shapes (>= 0; 0 when only touching)
  double normal_force = 0.0;  ///< [N] >= 0: the normal impulse over the step
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< [N] on the link (normal + friction), base
};

/// A point mass on the last body (sim_control_t ACTION_SET_PAYLOAD, a scenario payload event).
struct Payload {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< [m] in the last body's frame
  double mass = 0.0;                              ///< [kg]; 0: none
};

/// Largest |com| of a payload [m].
inline constexpr double kMaxPayloadOffset = 2.0;

/// Most obstacles the plant's world holds (Plant::set_obstacles refuses more): each is checked
/// against every link shape at each step's start (a bounding-sphere test, then Bullet's narrow
/// phase), and a new list is sampled in 1000 configurations.
inline constexpr int kMaxContactObstacles = 64;

/// True when `a` and `b` hold the same obstacles (ids, names, shapes, sizes and poses) in the
/// same order. Allocates nothing.
bool same_obstacles(const std::vector<ContactObstacle>& a, const std::vector<ContactObstacle>& b);

class Plant {
 public:
  /// Builds the multibody from the robot's model and the actuator layer from its actuator
  /// data, switched by the options. Throws PlantError naming what is missing (e.g. a motor
  /// constant when motors are on, or voltage mode without motors).
  Plant(const model::RobotDescription& robot, const PlantOptions& options);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  [[nodiscard]] int dof() const;
  [[nodiscard]] double dt() const;
  [[nodiscard]] int substeps() const;  ///< physics sub-steps per dt (1 if 0 in options)
  [[nodiscard]] double time() const;   ///< [s] since construction (reset does not rewind it)
  [[nodiscard]] std::int64_t step_count() const;
  /// The plant's true model: the robot file's with the payload in force (with_point_mass).
  [[nodiscard]] const model::Model& model() const;
  /// The robot file's model, without payload.
  [[nodiscard]] const model::Model& base_model() const;
  [[nodiscard]] const PlantOptions& options() const;

  /// Sets the joint state; rotors at zero transmission deflection, currents zero, the
  /// sensor delay line filled with the new state. Throws PlantError on wrong size or NaN.
  void set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);

  /// Puts a point mass `mass` [kg] at `com` [m] (the last body's frame) on the last body,
  /// replacing any earlier payload (mass 0 removes it): the last body's ten inertial parameters
  /// become model::with_point_mass of the robot file's. Bullet fixes a link's COM offset and
  /// principal axes at setup (setupRevolute's pivot-to-COM vector and parent-to-link rotation;
  /// only mass and the principal moments have setters), so the multibody is rebuilt from the new
  /// model with the joint positions and velocities kept; rotors, currents, the sensor delay line
  /// and sim time are untouched. Allocates. Throws PlantError (and changes nothing) when mass is
  /// not finite or not in [0, max_payload_mass()], or com is not finite or |com| >
  /// kMaxPayloadOffset.
  void set_payload(double mass, const Eigen::Vector3d& com);
  [[nodiscard]] const Payload& payload() const;
  /// [kg] the largest payload set_payload accepts: 10 times the robot file's total link mass.
  [[nodiscard]] double max_payload_mass() const;

  /// Advances the simulation by dt holding `input`. Throws PlantError on wrong size, non-finite
  /// values or voltage mode without motors (the node refuses such commands before this).
  /// Returns the measurement after the step (through the sensor layer).
  const Measurement& step(const Input& input);

  /// The world's obstacles from the next step on (replacing any before;
  /// PlantOptions::contact.obstacles at construction). Call it between steps, as often as the
  /// obstacles change: a list equal to the current one (same ids, names, shapes, sizes and poses
  /// in the same order) changes nothing, allocates nothing and returns false; another list
  /// rebuilds the contact world's obstacle pairs (allocates, and samples which link-obstacle
  /// pairs always overlap) and returns true. The last step's contacts() stay as they were.
  /// Throws PlantError (and changes nothing) on a non-finite pose, a size that is not > 0 or
  /// more than kMaxContactObstacles obstacles.
  bool set_obstacles(const std::vector<ContactObstacle>& obstacles);
  [[nodiscard]] const std::vector<ContactObstacle>& obstacles() const;

  /// The contacts of the last step (of its last sub-step): every point that carried a force or
  /// whose shapes overlapped. Empty with contact off; cleared by set_state.
  [[nodiscard]] const std::vector<Contact>& contacts() const;

  /// The link pairs the plant never collides (parent and child, and pairs whose shapes overlap
  /// in every sampled configuration), as "name-name (reason)".
  [[nodiscard]] std::vector<std::string> excluded_contact_pairs() const;

  /// The latest measurement (sensor layer applied).
  [[nodiscard]] const Measurement& measurement() const;
  /// The true state, no sensor effects.
  [[nodiscard]] const Measurement& truth() const;

  /// [J] kinetic energy of links and rotors (the rotors' own spin, eq. 18) + gravity potential +
  /// spring energy.
  [[nodiscard]] double mechanical_energy() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arm::plant
