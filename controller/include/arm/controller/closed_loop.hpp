// A law in closed loop with the plant library in-process: one command per plant step computed
// from plant.measurement(), no bus. The conformance checks (arm_law_conformance) and the
// controller tests run laws this way.
//   Trace tr = run_closed_loop(plant, *law, set_point(q_goal), 3.0);
//   tr.max_error_after(2.5);  tr.max_rise_of_v();
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "arm/controller/control_law.hpp"
#include "arm/plant/plant.hpp"

namespace arm::controller {

/// The rigid-body plant of Koditschek (1987)'s eq. 15: motors, friction, saturation, hard
/// stops and contact off, gravity as the robot file says. The laws' Lyapunov functions are
/// statements about eq. 15; the actuator layer adds reflected rotor inertia N^2 J_m and friction
/// the model library's M and k do not hold, and hard stops and contacts are outside forces.
plant::PlantOptions rigid_plant_options();

using ReferenceAt = std::function<Reference(double t)>;

/// One run: every sample's time, state, command, error and the law's report.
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

}  // namespace arm::controller
