#include "closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "../model/test_support.hpp"
#include "arm/model/dynamics.hpp"

namespace arm::controller::testing {

SoftArm soft_arm() {
  constexpr double kStiffness = 0.05;    // [N m/rad]
  constexpr double kModeDamping = 0.05;  // [-]
  SoftArm a;
  a.robot = model::testing::load_shipped("pendulum_1dof");
  model::Data d(a.robot.model);
  a.jl = model::mass_matrix(a.robot.model, d, Eigen::VectorXd::Zero(1))(0, 0);
  model::ActuatorSpec& act = a.robot.actuators.at(0);
  const double n = act.gear_ratio;
  a.jm = n * n * act.motor->rotor_inertia;
  a.k = kStiffness;
  const double reduced = a.jl * a.jm / (a.jl + a.jm);
  a.b = 2.0 * kModeDamping * std::sqrt(a.k * reduced);
  act.transmission = model::TransmissionSpec{a.k, a.b};
  return a;
}

plant::PlantOptions flexible_options() {
  plant::PlantOptions o;
  o.motors = true;
  o.inductance = false;
  o.flexible = true;
  o.friction = false;
  o.saturation = false;
  o.joint_limits = false;
  return o;
}

}  // namespace arm::controller::testing
