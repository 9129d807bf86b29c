#include "conformance_support.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace arm::controller::conformance {

bool Recorder::expect(bool ok, const std::string& what) {
  if (!ok) {
    result_.passed = false;
    result_.failures.push_back(what);
  }
  return ok;
}

plant::PlantOptions rigid_plant_options() {
  plant::PlantOptions o;
  o.motors = false;
  o.friction = false;
  o.saturation = false;
  o.joint_limits = false;
  return o;
}

ControlContext context_for(const model::RobotDescription& robot) {
  ControlContext c;
  c.model = robot.model;
  c.robot_model = robot.model;
  c.dt = rigid_plant_options().dt;
  return c;
}

std::optional<Accepted> accepting_robot(ControlLaw& law, const ConformanceOptions& options,
                                        Recorder& rec) {
  std::string why;
  for (const char* name : {"planar_2link", "pendulum_1dof"}) {
    model::RobotDescription robot = model::load_robot(name, options.robot_dirs);
    ControlContext c = context_for(robot);
    const ConfigureResult r = law.configure(c, {});
    if (r.ok) return Accepted{std::move(robot), c};
    why += fmt::format(" {}: {};", name, r.reason);
  }
  rec.expect(false, fmt::format("'{}' runs on neither planar_2link nor pendulum_1dof with its "
                                "defaults:{}",
                                law.name(), why));
  return std::nullopt;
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
                      double duration) {
  Trace trace;
  const double t0 = plant.time();
  const auto steps = static_cast<long>(std::llround(duration / plant.dt()));
  for (long k = 0; k <= steps; ++k) {
    const plant::Measurement& y = plant.measurement();
    const double t = plant.time() - t0;
    const JointState state{t, y.q, y.qd};
    const Reference r = reference(t);
    if (k == 0) law.activate(state, r);
    const Eigen::VectorXd tau = law.compute(state, r);
    trace.t.push_back(t);
    trace.qd.push_back(y.qd);
    trace.error.push_back(y.q - r.q);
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

}  // namespace arm::controller::conformance
