// Task objectives the controller tests share (built in code, as the bus or a scenario would give
// them): the end-point quadratic of eq. 19, obstacle potentials, navigation functions.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "arm/controller/control_law.hpp"
#include "arm/task/objective.hpp"
#include "closed_loop.hpp"

namespace arm::controller::testing {

/// eq. 19 in task space: eps = weight |y - goal|^2 for the end effector's origin.
inline task::Objective endpoint_objective(const model::Model& model, const Eigen::Vector3d& goal,
                                          double weight, std::int64_t id = 1) {
  task::Objective o;
  o.id = id;
  o.goal_kind = task::GoalKind::kTaskPosition;
  o.goal_position = goal;
  o.tool = task::tool_point(model, "", Eigen::Vector3d::Zero());
  o.terms.push_back({task::TermKind::kEndpointQuadratic, task::Space::kTask, "goal", weight, {}});
  return o;
}

inline task::Obstacle sphere(int id, const Eigen::Vector3d& centre, double radius) {
  task::Obstacle s;
  s.id = id;
  s.shape = task::Obstacle::Shape::kSphere;
  s.pose.translation() = centre;
  s.dims = {radius, 0.0, 0.0};
  return s;
}

/// A set point reference carrying an objective (the gradient law follows the objective, every
/// other law the set point).
inline ReferenceAt with_objective(const Eigen::VectorXd& q,
                                  std::shared_ptr<const task::Objective> objective) {
  return [q, objective](double) {
    Reference r{q, Eigen::VectorXd::Zero(q.size()), Eigen::VectorXd::Zero(q.size()), {}, {}};
    r.objective = objective;
    return r;
  };
}

}  // namespace arm::controller::testing
