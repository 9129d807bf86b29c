// The readers of a scenario file's values and sections that load_scenario uses (internal to
// arm_scenario): each reads one YAML node and throws ScenarioError naming file and key.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "arm/controller/registry.hpp"
#include "arm/launch/scenario.hpp"
#include "arm/model/yaml_reading.hpp"

namespace arm::launch::detail {

using model::YamlAt;

[[noreturn]] void fail(const YamlAt& at, const std::string& reason);
double positive(const YamlAt& at);
double non_negative(const YamlAt& at);
std::vector<double> joint_vector(const YamlAt& at, int dof, const std::string& robot);
std::string join(const std::vector<std::string>& names);
std::optional<Window> read_window(const YamlAt& at, double duration, bool with_tolerance);
void check_name(const YamlAt& at, const std::string& name);
void check_time(const YamlAt& at, double t, double duration);
CertificateExpectation read_certificate(const YamlAt& at, double duration,
                                        const controller::Registry& registry);

}  // namespace arm::launch::detail
