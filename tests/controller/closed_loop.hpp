// The closed loop the controller tests run: the plant library in-process, one command per
// plant step computed from plant.measurement(), no bus.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "arm/controller/control_law.hpp"
#include "arm/plant/plant.hpp"

namespace arm::controller::testing {

/// The rigid-body plant of Koditschek (1987)'s eq. 15: motors, friction, saturation and hard stops
/// off, gravity as the robot file says. The Lyapunov functions of the laws are statements about eq.
/// 15; the actuator layer adds reflected rotor inertia N^2 J_m and friction the model library's M
/// and k do not hold, and hard stops are outside forces.
plant::PlantOptions rigid_plant_options();

using ReferenceAt = std::function<Reference(double t)>;

struct Trace {
  std::vector<double> t;               ///< [s]
  std::vector<Eigen::VectorXd> q;      ///< [rad] measured
  std::vector<Eigen::VectorXd> qd;     ///< [rad/s]
  std::vector<Eigen::VectorXd> tau;    ///< [N m] commanded
  std::vector<Eigen::VectorXd> error;  ///< q - q_r [rad]
  std::vector<LyapunovReport> lyapunov;
  /// max over j of V_j - min_{i <= j} V_i: how far V ever rose above a value it had reached.
  [[nodiscard]] double max_rise_of_v() const;
  /// True if every sample's report was certified.
  [[nodiscard]] bool always_certified() const;
  /// max |q - q_r| over the samples with t >= from [rad].
  [[nodiscard]] double max_error_after(double from) const;
  /// max |q'| over the samples with t >= from [rad/s].
  [[nodiscard]] double max_speed_after(double from) const;
};

/// Activates `law` (already configured) at the plant's current measurement and runs it for
/// `duration` seconds. The reference is sampled at each command's time; `reference_offset`
/// shifts that sample (e.g. dt/2: the middle of the zero-order-hold interval).
Trace run_closed_loop(plant::Plant& plant, ControlLaw& law, const ReferenceAt& reference,
                      double duration, double reference_offset = 0.0);

/// A constant set point.
ReferenceAt set_point(const Eigen::VectorXd& q);

/// The 1-DOF arm with a soft transmission (a test arm): the shipped Qube-Servo's coupling puts
/// the rotor-against-arm mode near 500 Hz, at the 1 kHz control rate's Nyquist limit; here it is
/// softened to K_t = 0.05 N m/rad (mode ~25 Hz) with a damping ratio of 0.05, so that an
/// instability is the transmission's and not the sampler's alone. Rotor inertia (direct drive,
/// N = 1) and link inertia are the shipped ones.
struct SoftArm {
  model::RobotDescription robot;
  double jl = 0.0, jm = 0.0, k = 0.0, b = 0.0;  ///< link, rotor (joint side), spring, damper
};
SoftArm soft_arm();
/// Motors on (the rotor inertia through an ideal current amplifier, torque mode), flexible
/// transmission on, inductance, friction, saturation and hard stops off.
plant::PlantOptions flexible_options();

}  // namespace arm::controller::testing
