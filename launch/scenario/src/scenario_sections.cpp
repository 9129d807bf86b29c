// The readers of a scenario file's values and sections (scenario_sections.hpp); load_scenario
// (scenario.cpp) puts them together.
#include "scenario_sections.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "arm/controller/registry.hpp"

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

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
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
