// The readers of a scenario file's values and sections (scenario_sections.hpp); load_scenario
// (scenario.cpp) puts them together.
#include "scenario_sections.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "arm/controller/registry.hpp"
#include "arm/planner/planner_registry.hpp"
#include "arm/plant/plant.hpp"

namespace arm::launch::detail {

[[noreturn]] void fail(const YamlAt& at, const std::string& reason) {
  throw ScenarioError(fmt::format("{}: key '{}': {}", at.file, at.key, reason));
}

double positive(const YamlAt& at) {
  const double v = at.number();
  if (!(v > 0.0)) fail(at, fmt::format("must be > 0, got {}", v));
  return v;
}

double non_negative(const YamlAt& at) {
  const double v = at.number();
  if (v < 0.0) fail(at, fmt::format("must be >= 0, got {}", v));
  return v;
}

std::vector<double> joint_vector(const YamlAt& at, int dof, const std::string& robot) {
  if (!at.node.IsSequence()) fail(at, fmt::format("must be a list of {} numbers [rad]", dof));
  if (static_cast<int>(at.node.size()) != dof) {
    fail(at,
         fmt::format("has {} entries but robot '{}' has {} joints", at.node.size(), robot, dof));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < at.node.size(); ++i) out.push_back(at.at(i).number());
  return out;
}

// A point [m] as [x, y, z], finite, at most kMaxPayloadOffset from the body origin.
std::vector<double> payload_point(const YamlAt& at) {
  if (!at.node.IsSequence() || at.node.size() != 3) {
    fail(at, "must be a list of 3 numbers [m] (x, y, z in the last body's frame)");
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < 3; ++i) out.push_back(at.at(i).number());
  const double r = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
  if (!std::isfinite(r) || r > plant::kMaxPayloadOffset) {
    fail(at, fmt::format("is {} m from the last body's origin; at most {} m", r,
                         plant::kMaxPayloadOffset));
  }
  return out;
}

// A payload mass [kg]: finite, >= 0, at most 10 times the robot's total link mass (the plant's
// own bound, Plant::max_payload_mass).
double payload_mass(const YamlAt& at, const model::Model& m) {
  const double v = non_negative(at);
  double total = 0.0;
  for (const model::Body& b : m.bodies) total += b.inertial.mass;
  if (!std::isfinite(v) || v > 10.0 * total) {
    fail(at, fmt::format("{} kg is more than 10 times robot '{}''s total mass ({} kg)", v, m.name,
                         10.0 * total));
  }
  return v;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// "kp" or "kp[2]" -> ("kp", 2) / ("kp", -1); nullopt if malformed.
namespace {

std::optional<std::pair<std::string, long>> split_name(const std::string& key) {
  const auto open = key.find('[');
  if (open == std::string::npos) return std::make_pair(key, -1L);
  if (open == 0 || key.back() != ']' || open + 2 >= key.size()) return std::nullopt;
  const std::string index = key.substr(open + 1, key.size() - open - 2);
  char* end = nullptr;
  const long j = std::strtol(index.c_str(), &end, 10);
  if (end == index.c_str() || *end != '\0' || j < 0) return std::nullopt;
  return std::make_pair(key.substr(0, open), j);
}

}  // namespace

// gains: {kp: 20, kd: [3, 0.5], K1: [[..], [..]], "kd[1]": 0.5}
controller::ParameterValues read_gains(const controller::Registry& registry, const YamlAt& at,
                                       const std::string& law, int dof) {
  if (!at.node.IsMap()) fail(at, "must be a mapping of parameter names to values");
  const auto created = registry.create(law);
  const auto specs = created->parameter_specs();
  std::vector<std::string> known;
  known.reserve(specs.size());
  for (const auto& s : specs) known.push_back(s.name);
  controller::ParameterValues out;
  for (const auto& kv : at.node) {
    const std::string name = at.key_text(kv.first);
    const YamlAt value = at.child(name);
    const auto split = split_name(name);
    if (!split) fail(value, "a parameter name is 'name' or 'name[j]' with a joint index j >= 0");
    if (std::find(known.begin(), known.end(), split->first) == known.end()) {
      fail(value, fmt::format("law '{}' has no parameter '{}'; its parameters: {}", law,
                              split->first, join(known)));
    }
    if (split->second >= dof) {
      fail(value, fmt::format("joint index {} is out of range: the robot has {} joints",
                              split->second, dof));
    }
    std::vector<double>& values = out[name];
    if (value.node.IsScalar()) {
      values.push_back(value.number());
    } else if (value.node.IsSequence()) {
      for (std::size_t i = 0; i < value.node.size(); ++i) {
        const YamlAt item = value.at(i);
        if (item.node.IsSequence()) {  // a matrix row
          for (std::size_t k = 0; k < item.node.size(); ++k) values.push_back(item.at(k).number());
        } else {
          values.push_back(item.number());
        }
      }
      if (values.empty()) fail(value, "is an empty list");
    } else {
      fail(value, "must be a number, a list of numbers (per joint) or a list of rows (a matrix)");
    }
  }
  return out;
}

// The law exists, its gains configure on this robot (the controller node checks the same at
// start; here the error can name the key).
void check_law(const controller::Registry& registry, const YamlAt& law_at, const YamlAt& gains_at,
               const std::string& law, const controller::ParameterValues& gains,
               const model::RobotDescription& robot, double dt) {
  if (!registry.contains(law)) {
    fail(law_at, fmt::format("unknown law '{}'; known laws: {}", law, join(registry.names())));
  }
  auto probe = registry.create(law);
  controller::ControlContext context;
  context.model = robot.model;
  context.robot_model = robot.model;
  context.dt = dt;
  const auto r = probe->configure(context, gains);
  if (!r.ok) fail(gains_at, fmt::format("law '{}' refuses: {}", law, r.reason));
}

// controller.guard: {law: pd_gravity, gains: {...}, violations: 10, envelope: true,
// max_torque_jump: 50}; every key optional ({} is the defaults).
controller::CertificateGuardOptions read_guard(const YamlAt& at, const Scenario& s) {
  if (!at.node.IsMap()) {
    fail(at,
         "must be a mapping (law, gains, violations, envelope, max_torque_jump); {} for the "
         "defaults");
  }
  at.only_keys({"law", "gains", "violations", "envelope", "max_torque_jump"});
  controller::CertificateGuardOptions g;
  if (at.has("law")) g.law = at.child("law").text();
  const YamlAt law_at = at.has("law") ? at.child("law") : at;
  if (!controller::default_registry().contains(g.law)) {
    fail(law_at, fmt::format("unknown law '{}'; known laws: {}", g.law,
                             join(controller::default_registry().names())));
  }
  if (at.has("gains")) {
    g.gains = read_gains(controller::default_registry(), at.child("gains"), g.law, s.dof());
  }
  if (at.has("violations")) {
    const YamlAt v = at.child("violations");
    const double count = v.number();
    if (!(count >= 1.0) || count != std::floor(count) || count > 1e9) {
      fail(v, fmt::format("must be a whole number of reports >= 1, got {}", count));
    }
    g.violations = static_cast<int>(count);
  }
  if (at.has("envelope")) g.envelope = at.child("envelope").boolean();
  if (at.has("max_torque_jump")) g.max_torque_jump = positive(at.child("max_torque_jump"));
  controller::ControlContext context;
  context.model = s.robot_description.model;
  context.robot_model = s.robot_description.model;
  context.dt = s.plant.dt;
  if (auto bad = controller::certificate_guard_problem(g, context, "")) {
    fail(at.has("gains") ? at.child("gains") : law_at, *bad);
  }
  return g;
}

std::optional<Window> read_window(const YamlAt& at, double duration, bool with_tolerance) {
  Window w;
  if (at.node.IsScalar()) {
    if (!at.boolean()) return std::nullopt;
    return w;
  }
  if (with_tolerance) {
    at.only_keys({"from", "to", "tolerance"});
  } else {
    at.only_keys({"from", "to"});
  }
  if (at.has("from")) w.from = non_negative(at.child("from"));
  if (at.has("to")) {
    w.to = non_negative(at.child("to"));
    if (w.to < w.from) fail(at.child("to"), fmt::format("is before 'from' ({} s)", w.from));
  }
  if (duration > 0.0 && w.from > duration) {
    fail(at.child("from"), "is after the scenario's duration");
  }
  if (with_tolerance && at.has("tolerance")) w.tolerance = non_negative(at.child("tolerance"));
  return w;
}

SupervisorSection read_supervisor(const YamlAt& at) {
  at.only_keys({"planner", "params", "time_limit", "handback_distance", "settle_time",
                "max_attempts", "tracking_hold", "reselect_period", "reselects"});
  SupervisorSection sv;
  if (at.has("planner")) {
    const YamlAt p = at.child("planner");
    sv.planner = p.text();
    if (planner::find_planner(sv.planner) == nullptr) {
      fail(p, fmt::format("unknown planner '{}'; planners: {}", sv.planner,
                          planner::known_planner_list()));
    }
  }
  if (at.has("params")) {
    const YamlAt ps = at.child("params");
    if (!ps.node.IsMap()) fail(ps, "must be a mapping of parameter names to numbers");
    for (const auto& kv : ps.node) {
      const std::string name = ps.key_text(kv.first);
      const double v = ps.child(name).number();
      if (!std::isfinite(v)) fail(ps.child(name), "must be a finite number");
      sv.params.emplace_back(name, v);
    }
  }
  if (at.has("time_limit")) sv.time_limit = positive(at.child("time_limit"));
  if (at.has("handback_distance")) sv.handback_distance = positive(at.child("handback_distance"));
  if (at.has("settle_time")) sv.settle_time = non_negative(at.child("settle_time"));
  if (at.has("max_attempts")) {
    const YamlAt m = at.child("max_attempts");
    const double v = positive(m);
    if (v != std::floor(v) || v > 1000)
      fail(m, fmt::format("must be a whole number 1..1000, got {}", v));
    sv.max_attempts = static_cast<int>(v);
  }
  if (at.has("tracking_hold")) sv.tracking_hold = non_negative(at.child("tracking_hold"));
  if (at.has("reselect_period")) sv.reselect_period = positive(at.child("reselect_period"));
  if (at.has("reselects")) {
    const YamlAt m = at.child("reselects");
    const double v = non_negative(m);
    if (v != std::floor(v) || v > 1000)
      fail(m, fmt::format("must be a whole number 0..1000, got {}", v));
    sv.reselects = static_cast<int>(v);
  }
  return sv;
}

// The name becomes the default log file (<build>/runs/<name>.lcm) and a namespace prefix: a plain
// file name, so that it cannot point outside that directory.
void check_name(const YamlAt& at, const std::string& name) {
  const bool plain =
      !name.empty() && name != "." && name != ".." &&
      std::all_of(name.begin(), name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == '.';
      });
  if (!plain) {
    fail(at, fmt::format("'{}' is not a plain file name: use letters, digits, '_', '-' and '.' "
                         "(it names the run's log file)",
                         name));
  }
}

// Joint positions the plant accepts at start: each within its joint's range.
void check_in_range(const YamlAt& at, const std::vector<double>& q, const model::Model& m) {
  for (std::size_t i = 0; i < q.size(); ++i) {
    const model::Joint& j = m.bodies[i].joint;
    if (q[i] < j.lower || q[i] > j.upper) {
      fail(at.at(i), fmt::format("{} {} is outside joint '{}''s range [{}, {}]", q[i],
                                 j.type == model::JointType::kPrismatic ? "m" : "rad", j.name,
                                 j.lower, j.upper));
    }
  }
}

void check_time(const YamlAt& at, double t, double duration) {
  if (duration > 0.0 && t > duration) {
    fail(at, fmt::format("{} s is after the scenario's duration ({} s)", t, duration));
  }
}

// A mapping with exactly one of violations_max: N and expect_violation: {after: T, before: T2}.
namespace {

CertificateRule read_certificate_rule(const YamlAt& at, double duration) {
  if (!at.node.IsMap()) {
    fail(at, "must be a mapping: {violations_max: N} or {expect_violation: {after: T}}");
  }
  at.only_keys({"violations_max", "expect_violation"});
  CertificateRule rule;
  rule.key = at.key;
  const bool max = at.has("violations_max"), expect = at.has("expect_violation");
  if (max == expect) {
    fail(at, max ? "give violations_max or expect_violation, not both"
                 : "needs violations_max: N (at most N CERT_VIOLATED reports) or "
                   "expect_violation: {after: T} (a violation the run demonstrates)");
  }
  if (max) {
    const YamlAt m = at.child("violations_max");
    const double v = non_negative(m);
    if (v != std::floor(v)) fail(m, fmt::format("must be a whole number, got {}", v));
    rule.violations_max = static_cast<long>(v);
    return rule;
  }
  const YamlAt ev = at.child("expect_violation");
  if (!ev.node.IsMap()) fail(ev, "must be a mapping {after: T} or {after: T, before: T2} [s]");
  ev.only_keys({"after", "before"});
  const YamlAt after = ev.child("after");
  rule.violation_after = non_negative(after);
  check_time(after, *rule.violation_after, duration);
  if (ev.has("before")) {
    const YamlAt before = ev.child("before");
    rule.violation_before = non_negative(before);
    check_time(before, *rule.violation_before, duration);
    if (*rule.violation_before < *rule.violation_after) {
      fail(before, fmt::format("is before 'after' ({} s)", *rule.violation_after));
    }
  }
  return rule;
}

}  // namespace

// expect.certificate: the rule keys for every law, and law names with a rule of their own.
CertificateExpectation read_certificate(const YamlAt& at, double duration,
                                        const controller::Registry& registry) {
  if (!at.node.IsMap() || at.node.size() == 0) {
    fail(at,
         "must be a mapping: {violations_max: N}, {expect_violation: {after: T}}, or a law "
         "name with such a rule ({computed_torque: {violations_max: 0}})");
  }
  CertificateExpectation out;
  YAML::Node rest;  // the rule keys, read as one rule for every law
  for (const auto& kv : at.node) {
    const std::string name = at.key_text(kv.first);
    if (name == "violations_max" || name == "expect_violation") {
      rest[name] = kv.second;
      continue;
    }
    if (!registry.contains(name)) {
      fail(at.child(name),
           fmt::format("'{}' is neither violations_max, expect_violation nor a law; known laws: {}",
                       name, join(registry.names())));
    }
    out.laws.emplace_back(name, read_certificate_rule(at.child(name), duration));
  }
  if (rest.size() > 0) out.every = read_certificate_rule({rest, at.file, at.key}, duration);
  return out;
}

}  // namespace arm::launch::detail
