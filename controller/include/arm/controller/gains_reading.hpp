// Reading a law's name and gains from YAML (a scenario's controller and planner sections, its
// select events), each error naming the file and the key path (arm/model/yaml_reading.hpp):
//   x.yaml: key 'controller.gains.kq': law 'pd_gravity' has no parameter 'kq'; its parameters: kp,
//   kd
// Library arm_controller_yaml; no bus.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "arm/controller/certificate_guard.hpp"
#include "arm/controller/control_law.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/model.hpp"
#include "arm/model/yaml_reading.hpp"

namespace arm::controller {

/// "a, b, c".
std::string join_names(const std::vector<std::string>& names);

/// `gains: {kp: 20, kd: [3, 0.5], K1: [[..], [..]], "kd[1]": 0.5}` of law `law` (which
/// `registry` must know): each name one of the law's parameters, a joint index below `dof`, a
/// value a number, a list (per joint) or a list of rows (a matrix).
ParameterValues read_gains(const Registry& registry, const model::YamlAt& at,
                           const std::string& law, int dof);

/// The law exists in `registry` (else the error names `law_at`) and its gains configure on
/// `robot` with control period `dt` [s] (else the error names `gains_at`).
void check_law(const Registry& registry, const model::YamlAt& law_at, const model::YamlAt& gains_at,
               const std::string& law, const ParameterValues& gains, const model::Model& robot,
               double dt);

/// `guard: {law: pd_gravity, gains: {...}, violations: 10, envelope: true, max_torque_jump: 50}`
/// (every key optional; {} is the defaults), checked on `robot` with `dt` as
/// certificate_guard_problem() checks it. The guard's law is one of `registry` (the built-in
/// ones, and with controller.plugins theirs too).
CertificateGuardOptions read_guard(const model::YamlAt& at, const model::Model& robot, double dt,
                                   const Registry& registry = default_registry());

/// `plugins: [libmylaw.so, /abs/libother.so]`: control-law plugin files, relative ones resolved
/// against the folder of the YAML file `at.file`, loaded now (plugin_loader.hpp). `registry` is
/// default_registry() plus their laws; a plugin that does not load is an error naming the key.
struct Plugins {
  std::vector<std::string> paths;
  std::shared_ptr<const Registry> registry;
};
Plugins read_plugins(const model::YamlAt& at);

/// Parses "name=value" / "name[j]=value" (a command line's --gain) and appends the value to
/// `values[name]`. Returns "" or an error text naming the gain ("gain 'kp': 'x' is not a number").
std::string parse_gain(const std::string& text, ParameterValues& values);

}  // namespace arm::controller
