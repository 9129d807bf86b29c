#include "controller_config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <utility>

#include "arm/controller/gains_reading.hpp"
#include "arm/model/yaml_reading.hpp"

namespace arm::controller {

using model::YamlAt;

namespace {

// [m] farthest payload point from the last body's origin: the plant's bound
// (plant::kMaxPayloadOffset), so that a payload the controller assumes is one the plant takes.
constexpr double kMaxPayloadOffset = 2.0;
constexpr double kMaxModelScale = 100.0;  // [-] a typo guard: a model 100 times off is no model

}  // namespace

void ControllerConfig::validate(const model::Model& robot, const KeyName& name) const {
  const auto named = [&](const char* key) {
    return name ? name(key) : fmt::format("controller.{}", key);
  };
  const auto refuse = [&](const char* key, const std::string& reason) {
    throw std::invalid_argument(fmt::format("{}: {}", named(key), reason));
  };
  const auto positive = [&](const char* key, double v, const char* unit) {
    if (!(v > 0.0) || !std::isfinite(v))
      refuse(key, fmt::format("must be > 0 {}, got {}", unit, v));
  };
  const auto non_negative = [&](const char* key, double v, const char* unit) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      refuse(key, fmt::format("must be >= 0 {}, got {}", unit, v));
    }
  };
  positive("state_timeout", state_timeout, "s");
  if (max_state_jump < 1)
    refuse("max_state_jump", fmt::format("must be >= 1 (state seqs), got {}", max_state_jump));
  // +inf is a bound too (none) for these three
  if (!(max_torque_jump > 0.0)) {
    refuse("max_torque_jump", fmt::format("must be > 0 N m, got {}", max_torque_jump));
  }
  positive("status_period", status_period, "s");
  if (lyapunov_every < 1) {
    refuse("lyapunov_every", fmt::format("must be >= 1 (cycles), got {}", lyapunov_every));
  }
  if (!(envelope_domain > 0.0)) {
    refuse("envelope_domain", fmt::format("must be > 0 (rad, rad/s), got {}", envelope_domain));
  }
  if (!(disturbance_bound >= 0.0)) {
    refuse("disturbance_bound", fmt::format("must be >= 0 rad/s^2, got {}", disturbance_bound));
  }
  if (!set_point.empty()) {
    if (static_cast<int>(set_point.size()) != robot.dof()) {
      refuse("set_point", fmt::format("has {} entries but robot '{}' has {} joints",
                                      set_point.size(), robot.name, robot.dof()));
    }
    for (double x : set_point) {
      if (!std::isfinite(x)) refuse("set_point", "has a non-finite entry");
    }
  }
  positive("stall.velocity", stall.velocity_threshold, "rad/s");
  positive("stall.gradient", stall.gradient_threshold, "N m");
  positive("stall.task_gradient", stall.task_gradient_threshold, "N");
  positive("stall.sigma", stall.sigma_threshold, "(m/rad)");
  positive("stall.goal_tolerance", stall.goal_tolerance, "(m or rad)");
  positive("stall.dwell", stall.dwell_time, "s");
  non_negative("stall.resend_period", stall_resend_period, "s");
  non_negative("lyapunov_floor", lyapunov_monitor.absolute_floor, "(V's unit)");
  positive("rest.speed", rest.speed, "rad/s");
  positive("rest.dwell", rest.dwell, "s");
  positive("rest.tolerance", rest.tolerance, "rad");
  if (!(model_error.scale > 0.0) || !(model_error.scale <= kMaxModelScale)) {
    refuse("model_error.scale",
           fmt::format("must be in (0, {}], got {}", kMaxModelScale, model_error.scale));
  }
  non_negative("model_error.payload_mass", model_error.payload_mass, "kg");
  if (!model_error.payload_com.allFinite() || model_error.payload_com.norm() > kMaxPayloadOffset) {
    refuse("model_error.payload_com",
           fmt::format("is {} m from the last body's origin; at most {} m",
                       model_error.payload_com.norm(), kMaxPayloadOffset));
  }
}

const Registry& registry_of(const ControllerConfig& c) {
  return c.registry ? *c.registry : default_registry();
}

namespace {

// A payload mass [kg]: finite, >= 0, at most 10 times the robot's total link mass (the plant's
// own bound, Plant::max_payload_mass).
double payload_mass(const YamlAt& at, const model::Model& m) {
  const double v = at.non_negative();
  double total = 0.0;
  for (const model::Body& b : m.bodies) total += b.inertial.mass;
  if (!std::isfinite(v) || v > 10.0 * total) {
    at.fail(fmt::format("{} kg is more than 10 times robot '{}''s total mass ({} kg)", v, m.name,
                        10.0 * total));
  }
  return v;
}

// A point [m] as [x, y, z], at most kMaxPayloadOffset from the last body's origin.
Eigen::Vector3d payload_point(const YamlAt& at) {
  if (!at.node.IsSequence() || at.node.size() != 3) {
    at.fail("must be a list of 3 numbers [m] (x, y, z in the last body's frame)");
  }
  Eigen::Vector3d p(at.at(0).number(), at.at(1).number(), at.at(2).number());
  if (!p.allFinite() || p.norm() > kMaxPayloadOffset) {
    at.fail(fmt::format("is {} m from the last body's origin; at most {} m", p.norm(),
                        kMaxPayloadOffset));
  }
  return p;
}

}  // namespace

ControllerConfig read_controller_config(const YamlAt& at, const model::Model& robot, double dt) {
  at.only_keys({"plugins", "law", "gains", "state_timeout", "max_state_jump", "max_torque_jump",
                "status_period", "lyapunov_every", "envelope_domain", "disturbance_bound",
                "set_point", "stall", "rest", "model_error", "lyapunov_floor", "guard"});
  const int dof = robot.dof();
  ControllerConfig c;
  if (at.has("plugins")) {
    Plugins plugins = read_plugins(at.child("plugins"));
    c.plugins = std::move(plugins.paths);
    c.registry = std::move(plugins.registry);
  }
  const Registry& laws = registry_of(c);
  if (at.has("law")) c.law = at.child("law").text();
  if (at.has("gains") && c.law.empty()) {
    at.child("gains").fail(fmt::format("gains need a law ({})", at.path("law")));
  }
  if (!c.law.empty()) {
    const YamlAt law = at.child("law");
    if (!laws.contains(c.law)) {
      law.fail(fmt::format("unknown law '{}'; known laws: {}", c.law, join_names(laws.names())));
    }
    const YamlAt gains = at.has("gains") ? at.child("gains") : law;
    if (at.has("gains")) c.parameters = read_gains(laws, gains, c.law, dof);
    check_law(laws, law, gains, c.law, c.parameters, robot, dt);
  }
  if (at.has("state_timeout")) c.state_timeout = at.child("state_timeout").positive();
  if (at.has("max_state_jump")) {
    c.max_state_jump = at.child("max_state_jump").whole(1, 1000000000L, "states");
  }
  if (at.has("max_torque_jump")) c.max_torque_jump = at.child("max_torque_jump").positive();
  if (at.has("status_period")) c.status_period = at.child("status_period").positive();
  if (at.has("lyapunov_every")) {
    c.lyapunov_every = static_cast<int>(at.child("lyapunov_every").whole(1, 1000000, "cycles"));
  }
  if (at.has("envelope_domain")) c.envelope_domain = at.child("envelope_domain").positive();
  if (at.has("disturbance_bound")) {
    c.disturbance_bound = at.child("disturbance_bound").non_negative();
  }
  if (at.has("lyapunov_floor")) {
    c.lyapunov_monitor.absolute_floor = at.child("lyapunov_floor").non_negative();
  }
  if (at.has("set_point")) c.set_point = at.child("set_point").joint_vector(dof, robot.name);
  if (at.has("stall")) {
    const YamlAt st = at.child("stall");
    st.only_keys({"velocity", "gradient", "task_gradient", "sigma", "goal_tolerance", "dwell",
                  "resend_period"});
    StallOptions& o = c.stall;
    if (st.has("velocity")) o.velocity_threshold = st.child("velocity").positive();
    if (st.has("gradient")) o.gradient_threshold = st.child("gradient").positive();
    if (st.has("task_gradient")) o.task_gradient_threshold = st.child("task_gradient").positive();
    if (st.has("sigma")) o.sigma_threshold = st.child("sigma").positive();
    if (st.has("goal_tolerance")) o.goal_tolerance = st.child("goal_tolerance").positive();
    if (st.has("dwell")) o.dwell_time = st.child("dwell").positive();
    if (st.has("resend_period")) c.stall_resend_period = st.child("resend_period").non_negative();
  }
  if (at.has("rest")) {
    const YamlAt r = at.child("rest");
    r.only_keys({"speed", "dwell", "tolerance"});
    if (r.has("speed")) c.rest.speed = r.child("speed").positive();              // [rad/s]
    if (r.has("dwell")) c.rest.dwell = r.child("dwell").positive();              // [s]
    if (r.has("tolerance")) c.rest.tolerance = r.child("tolerance").positive();  // [rad]
  }
  if (at.has("model_error")) {
    const YamlAt me = at.child("model_error");
    me.only_keys({"payload_mass", "payload_com", "scale"});
    if (me.has("payload_mass")) {
      c.model_error.payload_mass = payload_mass(me.child("payload_mass"), robot);
    }
    if (me.has("payload_com")) c.model_error.payload_com = payload_point(me.child("payload_com"));
    if (me.has("scale")) {
      const YamlAt scale = me.child("scale");
      c.model_error.scale = scale.positive();
      if (c.model_error.scale > kMaxModelScale) {
        scale.fail(fmt::format("must be in (0, {}], got {}", kMaxModelScale, c.model_error.scale));
      }
    }
  }
  if (at.has("guard")) c.guard = read_guard(at.child("guard"), robot, dt, laws);
  // The same rules as for any other source (a new field's range is checked here too).
  try {
    c.validate(robot, [&](const std::string& key) {
      return fmt::format("{}: key '{}'", at.file, at.path(key));
    });
  } catch (const std::invalid_argument& e) {
    throw model::ModelError(e.what());
  }
  return c;
}

SelectEvent read_select_event(const YamlAt& at, const Registry& registry, const model::Model& robot,
                              double dt) {
  at.only_keys({"law", "gains"});
  SelectEvent ev;
  const YamlAt law = at.child("law");
  ev.law = law.text();
  if (!registry.contains(ev.law)) {
    law.fail(fmt::format("unknown law '{}'; known laws: {}", ev.law, join_names(registry.names())));
  }
  const YamlAt gains = at.has("gains") ? at.child("gains") : law;
  if (at.has("gains")) ev.gains = read_gains(registry, gains, ev.law, robot.dof());
  check_law(registry, law, gains, ev.law, ev.gains, robot, dt);
  return ev;
}

}  // namespace arm::controller
