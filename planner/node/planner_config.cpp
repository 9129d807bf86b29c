#include "planner_config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "arm/controller/gains_reading.hpp"
#include "arm/model/yaml_reading.hpp"
#include "arm/planner/planner_registry.hpp"

namespace arm::planner {

using model::YamlAt;

void PlannerConfig::validate(const KeyName& name) const {
  const auto refuse = [&](const char* key, const std::string& reason) {
    throw std::invalid_argument(
        fmt::format("{}: {}", name ? name(key) : fmt::format("planner.{}", key), reason));
  };
  const auto non_negative = [&](const char* key, double v, const char* unit) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      refuse(key, fmt::format("must be >= 0 {}, got {}", unit, v));
    }
  };
  const auto positive = [&](const char* key, double v, const char* unit) {
    if (!(v > 0.0) || !std::isfinite(v))
      refuse(key, fmt::format("must be > 0 {}, got {}", unit, v));
  };
  non_negative("acceleration_limit", acceleration_limit, "rad/s^2 (0 = default)");
  non_negative("knot_interval", knot_interval, "s (0 = off)");
  non_negative("resend_period", resend_period, "s (0 = never)");
  non_negative("trajectory_lead", trajectory_lead, "s");
  if (!supervisor.enabled) return;
  const SupervisorOptions& sv = supervisor;
  if (find_planner(sv.planner) == nullptr) {
    refuse("supervisor.planner",
           fmt::format("unknown planner '{}'; planners: {}", sv.planner, known_planner_list()));
  }
  for (const auto& [param, value] : sv.params) {
    if (!std::isfinite(value))
      refuse("supervisor.params", fmt::format("'{}' is not finite", param));
  }
  positive("supervisor.time_limit", sv.time_limit, "s");
  positive("supervisor.handback_distance", sv.handback_distance, "(m or rad)");
  non_negative("supervisor.settle_time", sv.settle_time, "s");
  non_negative("supervisor.tracking_hold", sv.tracking_hold, "s");
  positive("supervisor.reselect_period", sv.reselect_period, "s");
  if (sv.max_attempts < 1 || sv.max_attempts > 1000) {
    refuse("supervisor.max_attempts",
           fmt::format("must be a whole number 1..1000, got {}", sv.max_attempts));
  }
  if (sv.reselects < 0 || sv.reselects > 1000) {
    refuse("supervisor.reselects",
           fmt::format("must be a whole number 0..1000, got {}", sv.reselects));
  }
}

namespace {

SupervisorOptions read_supervisor(const YamlAt& at) {
  at.only_keys({"planner", "params", "time_limit", "handback_distance", "settle_time",
                "max_attempts", "tracking_hold", "reselect_period", "reselects"});
  SupervisorOptions sv;
  sv.enabled = true;
  if (at.has("planner")) {
    const YamlAt p = at.child("planner");
    sv.planner = p.text();
    if (find_planner(sv.planner) == nullptr) {
      p.fail(fmt::format("unknown planner '{}'; planners: {}", sv.planner, known_planner_list()));
    }
  }
  if (at.has("params")) {
    const YamlAt ps = at.child("params");
    if (!ps.node.IsMap()) ps.fail("must be a mapping of parameter names to numbers");
    for (const auto& kv : ps.node) {
      const std::string name = ps.key_text(kv.first);
      const double v = ps.child(name).number();
      if (!std::isfinite(v)) ps.child(name).fail("must be a finite number");
      sv.params.emplace_back(name, v);
    }
  }
  if (at.has("time_limit")) sv.time_limit = at.child("time_limit").positive();
  if (at.has("handback_distance")) sv.handback_distance = at.child("handback_distance").positive();
  if (at.has("settle_time")) sv.settle_time = at.child("settle_time").non_negative();
  if (at.has("max_attempts")) {
    const YamlAt m = at.child("max_attempts");
    const double v = m.positive();
    if (v != std::floor(v) || v > 1000) {
      m.fail(fmt::format("must be a whole number 1..1000, got {}", v));
    }
    sv.max_attempts = static_cast<int>(v);
  }
  if (at.has("tracking_hold")) sv.tracking_hold = at.child("tracking_hold").non_negative();
  if (at.has("reselect_period")) sv.reselect_period = at.child("reselect_period").positive();
  if (at.has("reselects")) {
    const YamlAt m = at.child("reselects");
    const double v = m.non_negative();
    if (v != std::floor(v) || v > 1000) {
      m.fail(fmt::format("must be a whole number 0..1000, got {}", v));
    }
    sv.reselects = static_cast<int>(v);
  }
  return sv;
}

}  // namespace

PlannerConfig read_planner_config(const YamlAt& at, const controller::Registry& laws,
                                  const model::Model& robot, double dt) {
  at.only_keys({"law", "gains", "tracking_law", "tracking_gains", "acceleration_limit",
                "resend_period", "knot_interval", "trajectory_lead", "supervisor"});
  const int dof = robot.dof();
  PlannerConfig c;
  if (at.has("law")) c.gradient_law = at.child("law").text();
  const YamlAt law = at.has("law") ? at.child("law") : at;
  if (at.has("gains")) {
    c.gradient_gains = controller::read_gains(laws, at.child("gains"), c.gradient_law, dof);
  }
  controller::check_law(laws, law, at.has("gains") ? at.child("gains") : law, c.gradient_law,
                        c.gradient_gains, robot, dt);
  if (at.has("tracking_law")) c.tracking_law = at.child("tracking_law").text();
  const YamlAt tlaw = at.has("tracking_law") ? at.child("tracking_law") : at;
  if (at.has("tracking_gains")) {
    c.tracking_gains =
        controller::read_gains(laws, at.child("tracking_gains"), c.tracking_law, dof);
  }
  controller::check_law(laws, tlaw, at.has("tracking_gains") ? at.child("tracking_gains") : tlaw,
                        c.tracking_law, c.tracking_gains, robot, dt);
  if (at.has("acceleration_limit")) {
    c.acceleration_limit = at.child("acceleration_limit").positive();
  }
  if (at.has("resend_period")) c.resend_period = at.child("resend_period").non_negative();
  if (at.has("knot_interval")) c.knot_interval = at.child("knot_interval").non_negative();
  if (at.has("trajectory_lead")) c.trajectory_lead = at.child("trajectory_lead").non_negative();
  if (at.has("supervisor")) c.supervisor = read_supervisor(at.child("supervisor"));
  try {
    c.validate(
        [&](const std::string& key) { return fmt::format("{}: key '{}'", at.file, at.path(key)); });
  } catch (const std::invalid_argument& e) {
    throw model::ModelError(e.what());
  }
  return c;
}

}  // namespace arm::planner
