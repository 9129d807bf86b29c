#include "arm/plant/plant_options.hpp"

#include <fmt/format.h>

#include <cmath>

#include "arm/model/yaml_reading.hpp"
#include "arm/plant/plant.hpp"

namespace arm::plant {

namespace {

using model::YamlAt;

double non_negative(const YamlAt& at, const std::string& k, double fallback) {
  if (!at.has(k)) return fallback;
  const double v = at.number(k);
  if (v < 0.0) {
    throw model::ModelError(
        fmt::format("{}: key '{}' must be >= 0, got {}", at.file, at.path(k), v));
  }
  return v;
}

bool flag(const YamlAt& at, const std::string& k, bool fallback) {
  return at.has(k) ? at.child(k).boolean() : fallback;
}

int count(const YamlAt& at, const std::string& k, int fallback, int lo, int hi) {
  if (!at.has(k)) return fallback;
  const double v = at.number(k);
  if (v != std::floor(v) || v < lo || v > hi) {
    throw model::ModelError(fmt::format("{}: key '{}' must be a whole number in [{}, {}], got {}",
                                        at.file, at.path(k), lo, hi, v));
  }
  return static_cast<int>(v);
}

// plant.contact: true/false, or a mapping of the contact options (every key optional).
void read_contact(const YamlAt& at, ContactOptions& c) {
  if (at.node.IsScalar()) {
    c.enabled = at.boolean();  // its error names the key: "must be true or false"
    return;
  }
  if (!at.node.IsMap()) {
    throw model::ModelError(fmt::format(
        "{}: key '{}' must be true, false or a mapping (enabled, self_collision, distance, slop, "
        "recovery, friction)",
        at.file, at.key));
  }
  at.only_keys({"enabled", "self_collision", "distance", "slop", "recovery", "friction"});
  c.enabled = flag(at, "enabled", c.enabled);
  c.self_collision = flag(at, "self_collision", c.self_collision);
  c.distance = non_negative(at, "distance", c.distance);
  c.slop = non_negative(at, "slop", c.slop);
  c.recovery = non_negative(at, "recovery", c.recovery);
  c.friction = non_negative(at, "friction", c.friction);
  if (!(c.distance > 0.0) || c.distance > 0.1) {
    throw model::ModelError(fmt::format("{}: key '{}' must be in (0, 0.1] m, got {}", at.file,
                                        at.path("distance"), c.distance));
  }
  if (!(c.slop < c.distance)) {
    throw model::ModelError(fmt::format("{}: key '{}' must be below distance ({} m), got {}",
                                        at.file, at.path("slop"), c.distance, c.slop));
  }
  if (c.recovery > 1.0) {
    throw model::ModelError(fmt::format("{}: key '{}' must be in [0, 1], got {}", at.file,
                                        at.path("recovery"), c.recovery));
  }
  if (c.friction > 10.0) {
    throw model::ModelError(fmt::format("{}: key '{}' must be in [0, 10], got {}", at.file,
                                        at.path("friction"), c.friction));
  }
}

}  // namespace

const char* integrator_name(Integrator integrator) {
  switch (integrator) {
    case Integrator::kRk4:
      return "rk4";
    case Integrator::kSemiImplicitEuler:
      break;
  }
  return "semi_implicit_euler";
}

std::optional<Integrator> parse_integrator(const std::string& name) {
  for (const Integrator i : {Integrator::kSemiImplicitEuler, Integrator::kRk4}) {
    if (name == integrator_name(i)) return i;
  }
  return std::nullopt;
}

PlantOptions load_plant_options(const std::string& file, const std::string& key) {
  try {
    YamlAt at = model::load_yaml_file(file);
    if (!key.empty()) at = at.child(key);
    at.only_keys({"dt", "integrator", "substeps", "motors", "inductance", "flexible", "friction",
                  "saturation", "gravity", "joint_limits", "solver_iterations", "sensors",
                  "fallback", "max_command_age", "contact"});
    PlantOptions o;
    o.dt = non_negative(at, "dt", o.dt);
    if (!(o.dt > 0.0) || o.dt > 0.1) {
      throw model::ModelError(
          fmt::format("{}: key '{}' must be in (0, 0.1] s, got {}", file, at.path("dt"), o.dt));
    }
    if (at.has("integrator")) {
      const std::string name = at.child("integrator").text();
      const std::optional<Integrator> i = parse_integrator(name);
      if (!i) {
        throw model::ModelError(
            fmt::format("{}: key '{}' must be semi_implicit_euler or rk4, got '{}'", file,
                        at.path("integrator"), name));
      }
      o.integrator = *i;
    }
    o.substeps = count(at, "substeps", o.substeps, 0, 10000);
    o.motors = flag(at, "motors", o.motors);
    o.inductance = flag(at, "inductance", o.inductance);
    o.flexible = flag(at, "flexible", o.flexible);
    o.friction = flag(at, "friction", o.friction);
    o.saturation = flag(at, "saturation", o.saturation);
    o.gravity = flag(at, "gravity", o.gravity);
    o.joint_limits = flag(at, "joint_limits", o.joint_limits);
    o.solver_iterations = count(at, "solver_iterations", o.solver_iterations, 1, 10000);
    o.max_command_age = non_negative(at, "max_command_age", o.max_command_age);
    if (!std::isfinite(o.max_command_age)) {
      throw model::ModelError(fmt::format("{}: key '{}' must be a finite number of seconds, got {}",
                                          file, at.path("max_command_age"), o.max_command_age));
    }
    if (at.has("sensors")) {
      const YamlAt s = at.child("sensors");
      s.only_keys({"delay_steps", "joint_encoder_counts", "motor_encoder_counts", "q_noise",
                   "qd_noise", "tau_noise", "seed"});
      o.sensors.delay_steps = count(s, "delay_steps", 0, 0, 100000);
      o.sensors.joint_encoder_counts = non_negative(s, "joint_encoder_counts", 0.0);
      o.sensors.motor_encoder_counts = non_negative(s, "motor_encoder_counts", 0.0);
      o.sensors.q_noise = non_negative(s, "q_noise", 0.0);
      o.sensors.qd_noise = non_negative(s, "qd_noise", 0.0);
      o.sensors.tau_noise = non_negative(s, "tau_noise", 0.0);
      o.sensors.seed = static_cast<std::uint64_t>(count(s, "seed", 1, 0, 2147483647));
    }
    if (at.has("contact")) read_contact(at.child("contact"), o.contact);
    if (at.has("fallback")) {
      const YamlAt f = at.child("fallback");
      f.only_keys({"kp", "kd", "gravity"});
      o.fallback.kp = non_negative(f, "kp", 0.0);
      o.fallback.kd = non_negative(f, "kd", 0.0);
      o.fallback.gravity = flag(f, "gravity", true);
    }
    return o;
  } catch (const model::ModelError& e) {
    throw PlantError(e.what());
  }
}

}  // namespace arm::plant
