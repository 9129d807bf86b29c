// Internal: one function per term kind. Point terms return the term's value [J] at the point y
// and set `grad` to its gradient D_y [J/m]; joint terms return the value and add D_q [J/rad]
// to `grad`. Every function includes the term's weight. Parameters are as validated by
// validate() (objective.cpp); the layouts are those of messages/objective_term_t.lcm.
#pragma once

#include <Eigen/Core>

#include "arm/model/model.hpp"
#include "arm/task/objective.hpp"
#include "arm/task/obstacle.hpp"

namespace arm::task::detail {

// Indices of the obstacle terms' optional last parameter: 0 = tool point, 1 = every point.
inline constexpr std::size_t kNewtonPointsParam = 2;
inline constexpr std::size_t kFirasPointsParam = 3;

/// True for an obstacle term that acts on every control point (the default), false for one
/// on the tool point only. False for other kinds.
bool acts_on_all_points(const Term& term);

/// True if the kind acts on the tool point (task space).
bool acts_on_tool_point(const Term& term);

// ---- task-space terms at the tool point (terms_task.cpp) ----
double endpoint_task(const Term& term, const Objective& objective, const Eigen::Vector3d& y,
                     Eigen::Vector3d& grad);
double impedance(const Term& term, const Objective& objective, const Eigen::Vector3d& y,
                 Eigen::Vector3d& grad);
double curve_trace(const Term& term, const Objective& objective, const Eigen::Vector3d& y,
                   Eigen::Vector3d& grad);
double navigation(const Term& term, const Objective& objective, const Eigen::Vector3d& y,
                  Eigen::Vector3d& grad);

// ---- obstacle terms, one point and one obstacle (terms_obstacle.cpp) ----
/// Newtonian inverse-square potential about the obstacle's centroid.
double newton(const Term& term, const Obstacle& obstacle, const Eigen::Vector3d& y,
              Eigen::Vector3d& grad);
/// Khatib's FIRAS potential of the clearance `distance.distance - radius` of a sphere of
/// `radius` whose centre has surface distance `distance`.
double firas(const Term& term, const SurfaceDistance& distance, double radius,
             Eigen::Vector3d& grad);

// ---- joint-space terms (terms_joint.cpp) ----
double endpoint_joint(const Term& term, const Objective& objective, const Eigen::VectorXd& q,
                      Eigen::VectorXd& grad);
double joint_limit(const Term& term, const model::Model& model, const Eigen::VectorXd& q,
                   Eigen::VectorXd& grad);

}  // namespace arm::task::detail
