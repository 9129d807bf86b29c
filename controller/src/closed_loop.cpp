// The closed loop of a law and the plant library (arm/controller/closed_loop.hpp).
#include "arm/controller/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace arm::controller {

plant::PlantOptions rigid_plant_options() {
  plant::PlantOptions o;
  o.motors = false;
  o.friction = false;
  o.saturation = false;
  o.joint_limits = false;
  o.contact.enabled = false;  // contact forces are outside forces too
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

}  // namespace arm::controller
