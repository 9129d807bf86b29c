#include "closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "../model/test_support.hpp"
#include "arm/model/dynamics.hpp"

namespace arm::controller::testing {

plant::PlantOptions rigid_plant_options() {
  plant::PlantOptions o;
  o.motors = false;
  o.friction = false;
  o.saturation = false;
  o.joint_limits = false;
  return o;
}

double Trace::max_rise_of_v() const {
  double lowest = std::numeric_limits<double>::infinity();
  double rise = 0.0;
  for (const auto& r : lyapunov) {
    lowest = std::min(lowest, r.value);
    rise = std::max(rise, r.value - lowest);
  }
  return rise;
}

bool Trace::always_certified() const {
  return std::all_of(lyapunov.begin(), lyapunov.end(),
                     [](const LyapunovReport& r) { return r.certified; });
}

double Trace::max_error_after(double from) const {
  double m = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= from) m = std::max(m, error[i].cwiseAbs().maxCoeff());
  }
  return m;
}

double Trace::max_speed_after(double from) const {
  double m = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= from) m = std::max(m, qd[i].cwiseAbs().maxCoeff());
  }
  return m;
}

Trace run_closed_loop(plant::Plant& plant, ControlLaw& law, const ReferenceAt& reference,
                      double duration, double reference_offset) {
  Trace trace;
  const double t0 = plant.time();
  const auto steps = static_cast<long>(std::llround(duration / plant.dt()));
  for (long k = 0; k <= steps; ++k) {
    const plant::Measurement& y = plant.measurement();
    const double t = plant.time() - t0;
    const JointState state{t, y.q, y.qd};
    const Reference r = reference(t + reference_offset);
    if (k == 0) law.activate(state, r);
    const Eigen::VectorXd tau = law.compute(state, r);
    trace.t.push_back(t);
    trace.q.push_back(y.q);
    trace.qd.push_back(y.qd);
    trace.tau.push_back(tau);
    trace.error.push_back(y.q - reference(t).q);
    trace.lyapunov.push_back(law.lyapunov(state, r));
    if (k < steps) plant.step({plant::InputMode::kTorque, tau});
  }
  return trace;
}

ReferenceAt set_point(const Eigen::VectorXd& q) {
  return [q](double) {
    return Reference{q, Eigen::VectorXd::Zero(q.size()), Eigen::VectorXd::Zero(q.size()), {}, {}};
  };
}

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
