// The conformance checks on a law's description, defaults, parameter refusals and activation
// (conformance.hpp); the closed loop is in conformance_closed_loop.cpp.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "arm/plant/plant.hpp"
#include "conformance_support.hpp"

namespace arm::controller::conformance {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

Reference at_rest(int n) { return {Eigen::VectorXd::Zero(n), {}, {}, {}, {}}; }

}  // namespace

CheckResult describes_itself(const Registry& registry, const std::string& name,
                             const ConformanceOptions& /*options*/) {
  Recorder rec("describes_itself");
  const auto law = registry.create(name);
  if (!rec.expect(law != nullptr, "the factory made no law")) return rec.result();
  rec.expect(law->name() == name,
             fmt::format("name() is '{}', registered as '{}'", law->name(), name));
  rec.expect(!law->description().empty(), "description() is empty");
  rec.expect(!law->equation().empty(), "equation() is empty");
  rec.expect(!law->configured(), "a new law says it is configured");
  rec.expect(!law->parameter_specs().empty(), "no parameters");
  for (const ParameterSpec& s : law->parameter_specs()) {
    rec.expect(!s.name.empty(), "a parameter has no name");
    rec.expect(!s.unit.empty(), fmt::format("parameter '{}' has no unit", s.name));
    rec.expect(!s.description.empty(), fmt::format("parameter '{}' has no description", s.name));
    rec.expect(s.lower_exclusive ? s.default_value > s.lower : s.default_value >= s.lower,
               fmt::format("parameter '{}': default {} below its lower bound {}", s.name,
                           s.default_value, s.lower));
    rec.expect(s.default_value <= s.upper,
               fmt::format("parameter '{}': default {} above its upper bound {}", s.name,
                           s.default_value, s.upper));
  }
  // Lifecycle order is enforced.
  const JointState x{0.0, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)};
  bool threw = false;
  try {
    (void)law->compute(x, at_rest(1));
  } catch (const ControlError&) {
    threw = true;
  }
  rec.expect(threw, "compute() before configure() and activate() did not throw ControlError");
  return rec.result();
}

CheckResult defaults_valid(const Registry& registry, const std::string& name,
                           const ConformanceOptions& options) {
  Recorder rec("defaults_valid");
  const auto law = registry.create(name);
  for (const char* robot_name : {"pendulum_1dof", "planar_2link", "puma560", "panda"}) {
    const model::RobotDescription robot = model::load_robot(robot_name, options.robot_dirs);
    const ConfigureResult r = law->configure(context_for(robot), {});
    // The only refusal with defaults is "this robot cannot run the law", naming the robot.
    if (!r.ok) {
      rec.expect(has(r.reason, robot_name),
                 fmt::format("refused {} without naming it: {}", robot_name, r.reason));
    }
    rec.note(fmt::format("{}: {}", robot_name, r.ok ? "runs" : "refused: " + r.reason));
  }
  (void)accepting_robot(*law, options, rec);
  return rec.result();
}

CheckResult refuses_bad_parameters(const Registry& registry, const std::string& name,
                                   const ConformanceOptions& options) {
  Recorder rec("refuses_bad_parameters");
  const auto law = registry.create(name);
  const auto a = accepting_robot(*law, options, rec);
  if (!a) return rec.result();
  const int n = a->context.model.dof();
  const auto expect_refused = [&](const ParameterValues& v, const std::string& param,
                                  const char* what) {
    const ConfigureResult r = law->configure(a->context, v);
    if (!rec.expect(!r.ok, fmt::format("{} of '{}' accepted", what, param))) return;
    rec.expect(has(r.reason, "'" + param + "'"),
               fmt::format("{} of '{}': the refusal does not name it: {}", what, param, r.reason));
    rec.expect(law->configured(),
               fmt::format("{} of '{}': a refusal must leave the law configured", what, param));
  };
  expect_refused({{"no_such_gain", {1.0}}}, "no_such_gain", "unknown name");
  for (const ParameterSpec& s : law->parameter_specs()) {
    expect_refused({{s.name, {kNaN}}}, s.name, "NaN");
    expect_refused({{s.name, {std::numeric_limits<double>::infinity()}}}, s.name, "Inf");
    expect_refused({{s.name, {}}}, s.name, "no value");
    if (std::isfinite(s.lower)) {
      expect_refused({{s.name, {s.lower_exclusive ? s.lower : s.lower - 1.0}}}, s.name, "below");
    }
    if (std::isfinite(s.upper)) expect_refused({{s.name, {2.0 * s.upper + 1.0}}}, s.name, "above");
    if (s.shape != ParameterShape::kScalar) {
      expect_refused(
          {{s.name, std::vector<double>(static_cast<std::size_t>(n + 1), s.default_value)}}, s.name,
          "wrong size");
    } else {
      expect_refused({{s.name, {s.default_value, s.default_value}}}, s.name, "two values");
    }
    if (s.shape == ParameterShape::kMatrix && n >= 2) {
      // Symmetric, eigenvalues d - 2d and d + 2d: indefinite.
      const auto dim = static_cast<std::size_t>(n);
      std::vector<double> m(dim * dim, 0.0);
      for (std::size_t i = 0; i < dim; ++i) m[i * dim + i] = s.default_value;
      m[1] = m[dim] = 2.0 * s.default_value;
      expect_refused({{s.name, m}}, s.name, "indefinite matrix");
      m[dim] = 0.0;
      expect_refused({{s.name, m}}, s.name, "asymmetric matrix");
    }
    if (s.shape == ParameterShape::kPerJoint) {
      std::vector<double> v(static_cast<std::size_t>(n), s.default_value);
      v.back() = kNaN;
      const ConfigureResult r = law->configure(a->context, {{s.name, v}});
      const std::string where = s.name + "'[" + std::to_string(n - 1) + "]";
      rec.expect(!r.ok && has(r.reason, where),
                 fmt::format("a NaN in joint {} of '{}' is not refused naming {}: {}", n - 1,
                             s.name, where, r.ok ? "accepted" : r.reason));
    }
  }
  // "name[j]" sets one joint of a per-joint parameter; a bad index is refused naming the key.
  for (const ParameterSpec& s : law->parameter_specs()) {
    if (s.shape != ParameterShape::kPerJoint) continue;
    const std::string key = s.name + "[" + std::to_string(n - 1) + "]";
    const ConfigureResult r = law->configure(a->context, {{key, {s.default_value}}});
    if (rec.expect(r.ok, fmt::format("'{}' refused: {}", key, r.reason))) {
      rec.expect(law->parameters().vector(s.name)[n - 1] == s.default_value,
                 fmt::format("'{}' did not set joint {}", key, n - 1));
    }
    expect_refused({{s.name + "[" + std::to_string(n) + "]", {s.default_value}}}, s.name,
                   "joint index out of range");
    expect_refused({{key, {kNaN}}}, s.name, "NaN in one joint");
  }
  // Wrong-sized states are refused by compute, naming the field.
  (void)law->configure(a->context, {});
  law->activate({0.0, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)}, at_rest(n));
  try {
    (void)law->compute({0.0, Eigen::VectorXd::Zero(n + 1), Eigen::VectorXd::Zero(n)}, at_rest(n));
    rec.expect(false, "a wrong-sized q was accepted by compute()");
  } catch (const ControlError& e) {
    rec.expect(has(e.what(), "state.q"),
               fmt::format("a wrong-sized q is refused without naming state.q: {}", e.what()));
  }
  return rec.result();
}

// A law taking over a moving arm must not add a jump of its own: its first command equals the
// command of the same law had it been running all along (memoryless laws, to rounding, 1e-12
// relative), i.e. the jump from the previous law is only what the new law's gains and model imply
// at that state. A law with memory (the open-loop impulse) restarts its plan from the state: its
// first command must be finite and the same on re-activation.
CheckResult bumpless_activation(const Registry& registry, const std::string& name,
                                const ConformanceOptions& options) {
  Recorder rec("bumpless_activation");
  const auto running = registry.create(name);
  const auto a = accepting_robot(*running, options, rec);
  if (!a) return rec.result();
  const int n = a->context.model.dof();
  plant::Plant plant(a->robot, rigid_plant_options());
  plant.set_state(Eigen::VectorXd::Constant(n, 0.3), Eigen::VectorXd::Constant(n, 0.8));
  const auto reference = set_point(Eigen::VectorXd::Constant(n, 0.6));
  (void)run_closed_loop(plant, *running, reference, 0.2);
  const plant::Measurement& y = plant.measurement();
  const JointState now{0.2, y.q, y.qd};
  if (!rec.expect(y.qd.norm() > 1e-3, "the arm is not moving after 0.2 s")) return rec.result();

  const auto fresh = registry.create(name);
  const ConfigureResult c = fresh->configure(a->context, {});
  if (!rec.expect(c.ok, "a second instance refuses its defaults: " + c.reason)) {
    return rec.result();
  }
  fresh->activate(now, reference(0.2));
  const Eigen::VectorXd first = fresh->compute(now, reference(0.2));
  if (!rec.expect(first.allFinite(), "the first command is not finite")) return rec.result();
  if (!fresh->has_memory()) {
    const Eigen::VectorXd continued = running->compute(now, reference(0.2));
    const double jump = (first - continued).norm();
    rec.expect(jump <= 1e-12 * std::max(1.0, continued.norm()),
               fmt::format("the first command differs from the running law's by {} N m", jump));
    rec.note(fmt::format("jump of its own {} N m", jump));
  } else {
    fresh->activate(now, reference(0.2));
    rec.expect(fresh->compute(now, reference(0.2)) == first,
               "re-activation from the same state gives another first command");
  }
  return rec.result();
}

}  // namespace arm::controller::conformance
