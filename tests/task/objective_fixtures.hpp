// Test worlds for the objective tests: obstacles near each shipped arm, and one term of each kind.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "arm/model/model.hpp"
#include "arm/task/objective.hpp"

namespace arm::task::testing {

inline Obstacle make_obstacle(int id, Obstacle::Shape shape, const Eigen::Vector3d& position,
                              const Eigen::Vector3d& dims, double angle = 0.0,
                              const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ()) {
  Obstacle o;
  o.id = id;
  o.name = "obstacle" + std::to_string(id);
  o.shape = shape;
  o.pose = Eigen::Translation3d(position) * Eigen::AngleAxisd(angle, axis.normalized());
  o.dims = dims;
  return o;
}

inline Term make_term(TermKind kind, double weight, std::vector<double> params,
                      Space space = Space::kTask, std::string label = "") {
  Term t;
  t.kind = kind;
  t.space = space;
  t.weight = weight;
  t.params = std::move(params);
  t.label = label.empty() ? std::string(term_kind_name(kind)) : std::move(label);
  return t;
}

/// A goal, a tool point and three obstacles (sphere, rotated box, rotated cylinder) inside the
/// reach of the arm, without terms. planar_2link: shoulder at (0, 0, 0.6), reach 0.52 m in the
/// y-z plane; panda: base at the origin, reach ~0.85 m.
inline Objective base_objective(const model::Model& model) {
  Objective o;
  o.goal_kind = GoalKind::kJointAndTaskPosition;
  o.q_goal = Eigen::VectorXd::Constant(model.dof(), 0.3);
  o.tool = tool_point(model, "", Eigen::Vector3d(0.0, 0.0, 0.0));
  if (model.name == "planar_2link") {
    o.goal_position = Eigen::Vector3d(0.0, 0.3, 0.45);
    o.obstacles = {
        make_obstacle(1, Obstacle::Shape::kSphere, {0.0, -0.3, 0.35}, {0.06, 0.0, 0.0}),
        make_obstacle(2, Obstacle::Shape::kBox, {0.03, 0.35, 0.85}, {0.1, 0.12, 0.08}, 0.4,
                      {1.0, 0.3, 0.2}),
        make_obstacle(3, Obstacle::Shape::kCylinder, {0.02, -0.25, 0.9}, {0.04, 0.2, 0.0}, 1.1,
                      {1.0, 0.0, 0.0}),
    };
  } else {
    o.goal_position = Eigen::Vector3d(0.4, 0.2, 0.5);
    o.obstacles = {
        make_obstacle(1, Obstacle::Shape::kSphere, {0.5, -0.2, 0.5}, {0.1, 0.0, 0.0}),
        make_obstacle(2, Obstacle::Shape::kBox, {0.3, 0.4, 0.3}, {0.2, 0.1, 0.3}, 0.5,
                      {0.2, 1.0, 0.1}),
        make_obstacle(3, Obstacle::Shape::kCylinder, {0.2, 0.0, 0.95}, {0.05, 0.4, 0.0}, 1.2,
                      {1.0, 0.5, 0.0}),
    };
  }
  return o;
}

/// A navigation term whose workspace sphere holds the arm's reach and the three obstacles.
inline Term navigation_term(const model::Model& model, double kappa) {
  if (model.name == "planar_2link") {
    return make_term(TermKind::kNavigation, 2.0, {kappa, 0.7, 0.0, 0.0, 0.6});
  }
  return make_term(TermKind::kNavigation, 2.0, {kappa, 1.3, 0.0, 0.0, 0.35});
}

/// One term of every kind (and both spaces and point sets where a kind has them), labelled.
inline std::vector<Term> every_term_kind(const model::Model& model) {
  return {
      make_term(TermKind::kEndpointQuadratic, 3.0, {}, Space::kTask, "endpoint task"),
      make_term(TermKind::kEndpointQuadratic, 0.7, {}, Space::kJoint, "endpoint joint"),
      make_term(TermKind::kObstacleNewton, 0.01, {-1, 0.05}, Space::kTask, "newton all points"),
      make_term(TermKind::kObstacleNewton, 0.01, {2, 0.0, 0}, Space::kTask, "newton tool, id 2"),
      make_term(TermKind::kObstacleFiras, 0.002, {-1, 0.4, 0.005}, Space::kTask,
                "firas all points"),
      make_term(TermKind::kObstacleFiras, 0.002, {3, 0.5, 0.01, 0}, Space::kTask,
                "firas tool, id 3"),
      make_term(TermKind::kCurveTrace, 4.0,
                {2.0, 5.0, std::cos(0.3), 0.0, std::sin(0.3), 0.0, 2, 0.5, -1.0, 0.2, 3.0},
                Space::kTask, "curve trace"),
      make_term(TermKind::kImpedance, 1.0, {200.0, 50.0, 400.0, 10.0, 10.0, 10.0}, Space::kTask,
                "impedance"),
      navigation_term(model, 3.0),
      make_term(TermKind::kJointLimit, 0.01, {0.8, 0.02}, Space::kJoint, "joint limit"),
  };
}

}  // namespace arm::task::testing
