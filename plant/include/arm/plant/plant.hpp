// The simulated arm: a Bullet multibody (double precision) with an actuator layer (DC motors,
// armature inductance, flexible or rigid transmissions, friction, saturation) and a sensor layer
// (delay, encoder quantization, seeded noise). A pure step: no bus, no clock, no threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <stdexcept>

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
  [[nodiscard]] const model::Model& model() const;
  [[nodiscard]] const PlantOptions& options() const;

  /// Sets the joint state; rotors at zero transmission deflection, currents zero, the
  /// sensor delay line filled with the new state. Throws PlantError on wrong size or NaN.
  void set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);

  /// Advances the simulation by dt holding `input`. Throws PlantError on wrong size, non-finite
  /// values or voltage mode without motors (the node refuses such commands before this).
  /// Returns the measurement after the step (through the sensor layer).
  const Measurement& step(const Input& input);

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
