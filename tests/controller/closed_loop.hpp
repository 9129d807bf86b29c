// The closed loop the controller tests run: the plant library in-process, one command per
// plant step computed from plant.measurement(), no bus.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "arm/controller/closed_loop.hpp"
#include "arm/controller/control_law.hpp"
#include "arm/plant/plant.hpp"

namespace arm::controller::testing {

// The closed loop itself is the controller library's (arm/controller/closed_loop.hpp).
using controller::ReferenceAt;
using controller::rigid_plant_options;
using controller::run_closed_loop;
using controller::set_point;
using controller::Trace;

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
