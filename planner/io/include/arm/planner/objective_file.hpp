// Task objectives written by people: the `objective:` of a scenario event, or a file of its own
// (armctl objective --file). Keys name the terms' parameters, so nobody counts params[] slots:
//
//   goal: {position: [0.4, 0.2, 0.5]}          # [m] base frame; or {q: [...]} [rad]; or both
//   tool: {link: panda_hand, point: [0, 0, 0.1]}   # optional; default: the end effector's origin
//   obstacles:
//     - {id: 1, sphere: {radius: 0.1}, position: [0.5, 0.0, 0.4]}
//     - {id: 2, box: {size: [0.2, 0.2, 0.4]}, position: [...], quaternion: [1, 0, 0, 0]}
//     - {id: 3, cylinder: {radius: 0.05, length: 0.5}, position: [...]}
//   terms:
//     - {kind: endpoint, weight: 50}                       # eq. 19 [J/m^2]; space: task | joint
//     - {kind: newton, weight: 0.02, obstacle: -1, softening: 0.0, points: arm}   # [J m^2]
//     - {kind: firas, weight: 0.01, obstacle: -1, influence: 0.15, rho_min: 0.005, points: arm}
//     - {kind: curve, weight: 10, alpha2: 1, alpha3: 1, frame: [1, 0, 0, 0], a2: [0.5], a3: []}
//     - {kind: impedance, weight: 1, stiffness: [200, 200, 200], damping: [20, 20, 20]}
//     - {kind: navigation, weight: 5, kappa: 4, workspace_radius: 1.0, workspace_center: [0,0,0]}
//     - {kind: joint_limit, weight: 0.01, influence: 0.2, s_min: 0.01}
//
// Formulas and units: messages/objective_term_t.lcm. Every error is a model::ModelError naming
// the file, the key and the reason; the result has passed task::validate().
#pragma once

#include <cstdint>
#include <string>

#include "arm/model/model.hpp"
#include "arm/model/yaml_reading.hpp"
#include "arm/task/objective.hpp"

namespace arm::planner {

/// The objective a YAML mapping describes, with the given id and version 0.
task::Objective read_objective(const model::YamlAt& at, const model::Model& model, std::int64_t id);

/// A file holding one such mapping (at the top level).
task::Objective load_objective_file(const std::string& file, const model::Model& model,
                                    std::int64_t id = 1);

/// The frame name and offset the objective's tool point was given with (for task_objective_t's
/// tool_link / tool_point), as read_objective() read them.
struct ToolSpec {
  std::string link;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};
ToolSpec read_tool(const model::YamlAt& at);

}  // namespace arm::planner
