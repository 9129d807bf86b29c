#include "arm/controller/gains_reading.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <utility>

#include "arm/controller/plugin_loader.hpp"

namespace arm::controller {

using model::YamlAt;

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

namespace {

// "kp" or "kp[2]" -> ("kp", 2) / ("kp", -1); nullopt if malformed.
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

ParameterValues read_gains(const Registry& registry, const YamlAt& at, const std::string& law,
                           int dof) {
  if (!at.node.IsMap()) at.fail("must be a mapping of parameter names to values");
  const auto created = registry.create(law);
  const auto specs = created->parameter_specs();
  std::vector<std::string> known;
  known.reserve(specs.size());
  for (const auto& s : specs) known.push_back(s.name);
  ParameterValues out;
  for (const auto& kv : at.node) {
    const std::string name = at.key_text(kv.first);
    const YamlAt value = at.child(name);
    const auto split = split_name(name);
    if (!split) value.fail("a parameter name is 'name' or 'name[j]' with a joint index j >= 0");
    if (std::find(known.begin(), known.end(), split->first) == known.end()) {
      value.fail(fmt::format("law '{}' has no parameter '{}'; its parameters: {}", law,
                             split->first, join_names(known)));
    }
    if (split->second >= dof) {
      value.fail(fmt::format("joint index {} is out of range: the robot has {} joints",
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
      if (values.empty()) value.fail("is an empty list");
    } else {
      value.fail("must be a number, a list of numbers (per joint) or a list of rows (a matrix)");
    }
  }
  return out;
}

void check_law(const Registry& registry, const YamlAt& law_at, const YamlAt& gains_at,
               const std::string& law, const ParameterValues& gains, const model::Model& robot,
               double dt) {
  if (!registry.contains(law)) {
    law_at.fail(fmt::format("unknown law '{}'; known laws: {}", law, join_names(registry.names())));
  }
  auto probe = registry.create(law);
  ControlContext context;
  context.model = robot;
  context.robot_model = robot;
  context.dt = dt;
  const auto r = probe->configure(context, gains);
  if (!r.ok) gains_at.fail(fmt::format("law '{}' refuses: {}", law, r.reason));
}

CertificateGuardOptions read_guard(const YamlAt& at, const model::Model& robot, double dt,
                                   const Registry& registry) {
  if (!at.node.IsMap()) {
    at.fail(
        "must be a mapping (law, gains, violations, envelope, max_torque_jump); {} for the "
        "defaults");
  }
  at.only_keys({"law", "gains", "violations", "envelope", "max_torque_jump"});
  CertificateGuardOptions g;
  if (at.has("law")) g.law = at.child("law").text();
  const YamlAt law_at = at.has("law") ? at.child("law") : at;
  if (!registry.contains(g.law)) {
    law_at.fail(
        fmt::format("unknown law '{}'; known laws: {}", g.law, join_names(registry.names())));
  }
  if (at.has("gains")) g.gains = read_gains(registry, at.child("gains"), g.law, robot.dof());
  if (at.has("violations")) {
    const YamlAt v = at.child("violations");
    const double count = v.number();
    if (!(count >= 1.0) || count != std::floor(count) || count > 1e9) {
      v.fail(fmt::format("must be a whole number of reports >= 1, got {}", count));
    }
    g.violations = static_cast<int>(count);
  }
  if (at.has("envelope")) g.envelope = at.child("envelope").boolean();
  if (at.has("max_torque_jump")) g.max_torque_jump = at.child("max_torque_jump").positive();
  ControlContext context;
  context.model = robot;
  context.robot_model = robot;
  context.dt = dt;
  if (auto bad = certificate_guard_problem(g, context, "", registry)) {
    (at.has("gains") ? at.child("gains") : law_at).fail(*bad);
  }
  return g;
}

Plugins read_plugins(const YamlAt& at) {
  if (!at.node.IsSequence() || at.node.size() == 0) {
    at.fail("must be a list of control-law plugin files (shared libraries)");
  }
  const std::filesystem::path folder = std::filesystem::path(at.file).parent_path();
  Plugins out;
  out.paths.reserve(at.node.size());
  for (std::size_t i = 0; i < at.node.size(); ++i) {
    const std::filesystem::path p(at.at(i).text());
    out.paths.push_back(p.is_relative() ? (folder / p).string() : p.string());
  }
  try {
    out.registry = registry_with_plugins(out.paths);
  } catch (const PluginError& e) {
    at.fail(e.what());
  }
  return out;
}

std::string parse_gain(const std::string& text, ParameterValues& values) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    return fmt::format("gain '{}' is not name=value (e.g. kp=20 or kd[1]=0.5)", text);
  }
  const std::string name = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end == value.c_str() || *end != '\0') {
    return fmt::format("gain '{}': '{}' is not a number", text, value);
  }
  if (!std::isfinite(v)) {  // strtod takes "nan" and "inf", and overflows to inf
    return fmt::format("gain '{}': '{}' is not a finite number", text, value);
  }
  values[name].push_back(v);
  return "";
}

}  // namespace arm::controller
