// evaluate(): eps~(q) = eps(g(q)) and D_q eps~ (Koditschek (1987), sec. 4.2.2, eq. 21), the sum of
// the terms.
//
// Point terms produce a force f_p = -D_p eps at points p of the arm (the tool point and the
// control points); D_q eps~ = sum_p Dg_p(q)^T D_p eps. Rather than forming each point's 3 x n
// Jacobian, the point gradients are summed per body as a force F and a moment M = sum p x f
// about the base origin, summed over each subtree in one backward pass, and projected on each
// joint: revolute j, axis z_j through o_j: (D_q eps)_j = z_j . (M_j - o_j x F_j); prismatic:
// z_j . F_j. That is O(points + n) and allocates nothing.
#include <fmt/format.h>

#include <cmath>

#include "arm/model/kinematics.hpp"
#include "arm/task/objective.hpp"
#include "terms.hpp"

namespace arm::task {

ObjectiveData::ObjectiveData(const model::Model& model, const Objective& objective)
    : gradient(Eigen::VectorXd::Zero(model.dof())),
      task_gradient(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())),
      tool_position(Eigen::Vector3d::Zero()),
      tool_jacobian(Eigen::MatrixXd::Zero(3, model.dof())),
      term_values(objective.terms.size(), 0.0),
      model_data(model),
      point_jacobian(Eigen::MatrixXd::Zero(3, model.dof())),
      body_force(static_cast<std::size_t>(model.dof()), Eigen::Vector3d::Zero()),
      body_moment(static_cast<std::size_t>(model.dof()), Eigen::Vector3d::Zero()) {
  validate(objective, model);
  points.push_back(objective.tool);
  // Control points: for the obstacle terms and the clearance; without obstacles neither needs
  // them.
  if (!objective.obstacles.empty()) {
    for (ArmPoint& p : control_points(model)) points.push_back(std::move(p));
  }
  point_position.assign(points.size(), Eigen::Vector3d::Zero());
  distance.assign(points.size() * objective.obstacles.size(), SurfaceDistance{});
  term_obstacle.assign(objective.terms.size(), -1);
  for (std::size_t t = 0; t < objective.terms.size(); ++t) {
    const Term& term = objective.terms[t];
    if (term.kind != TermKind::kObstacleNewton && term.kind != TermKind::kObstacleFiras) continue;
    const int id = static_cast<int>(term.params[0]);
    for (std::size_t o = 0; o < objective.obstacles.size() && id != -1; ++o) {
      if (objective.obstacles[o].id == id) term_obstacle[t] = static_cast<int>(o);
    }
  }
}

namespace {

// Adds the gradient `g` [J/m] at point p (base frame) of body `body` to the body sums.
void add_point_gradient(ObjectiveData& data, int body, const Eigen::Vector3d& p,
                        const Eigen::Vector3d& g) {
  if (body < 0) return;  // a point on the fixed base does not move
  const auto b = static_cast<std::size_t>(body);
  data.body_force[b] += g;
  data.body_moment[b] += p.cross(g);
}

// One obstacle term over its points and obstacles; returns its value.
double obstacle_term(const Objective& objective, ObjectiveData& data, std::size_t t) {
  const Term& term = objective.terms[t];
  const std::size_t n_obs = objective.obstacles.size();
  const std::size_t n_points = detail::acts_on_all_points(term) ? data.points.size() : 1;
  const int only = data.term_obstacle[t];
  const std::size_t first = only < 0 ? 0 : static_cast<std::size_t>(only);
  const std::size_t last = only < 0 ? n_obs : first + 1;
  double value = 0.0;
  Eigen::Vector3d g;
  for (std::size_t p = 0; p < n_points; ++p) {
    const Eigen::Vector3d& y = data.point_position[p];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t o = first; o < last; ++o) {
      if (term.kind == TermKind::kObstacleNewton) {
        value += detail::newton(term, objective.obstacles[o], y, g);
      } else {
        value += detail::firas(term, data.distance[p * n_obs + o], data.points[p].radius, g);
      }
      sum += g;
    }
    add_point_gradient(data, data.points[p].body, y, sum);
    if (p == 0) data.task_gradient += sum;
  }
  return value;
}

}  // namespace

double evaluate(const model::Model& model, const Objective& objective, ObjectiveData& data,
                const Eigen::VectorXd& q) {
  const int n = model.dof();
  if (q.size() != n) {
    throw ObjectiveError(fmt::format("evaluate: q has {} entries but robot '{}' has {} joints",
                                     q.size(), model.name, n));
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(q[i])) {
      throw ObjectiveError(fmt::format("evaluate: q[{}] (joint '{}') is not finite: {}", i,
                                       model.bodies[static_cast<std::size_t>(i)].joint.name, q[i]));
    }
  }
  if (data.term_values.size() != objective.terms.size() || data.gradient.size() != n ||
      data.distance.size() != data.points.size() * objective.obstacles.size()) {
    throw ObjectiveError("evaluate: ObjectiveData was built for another objective or model");
  }

  const auto& frames = model::forward_kinematics(model, data.model_data, q);
  for (std::size_t p = 0; p < data.points.size(); ++p) {
    const ArmPoint& ap = data.points[p];
    data.point_position[p] =
        ap.body < 0 ? ap.offset : frames[static_cast<std::size_t>(ap.body)] * ap.offset;
  }
  data.tool_position = data.point_position[0];
  model::point_jacobian(model, data.model_data, objective.tool.body, objective.tool.offset,
                        data.point_jacobian);
  data.tool_jacobian = data.point_jacobian;

  const std::size_t n_obs = objective.obstacles.size();
  data.clearance = std::numeric_limits<double>::infinity();
  for (std::size_t p = 0; p < data.points.size(); ++p) {
    for (std::size_t o = 0; o < n_obs; ++o) {
      SurfaceDistance& d = data.distance[p * n_obs + o];
      d = surface_distance(objective.obstacles[o], data.point_position[p]);
      data.clearance = std::min(data.clearance, d.distance - data.points[p].radius);
    }
  }

  for (std::size_t b = 0; b < data.body_force.size(); ++b) {
    data.body_force[b].setZero();
    data.body_moment[b].setZero();
  }
  data.gradient.setZero();
  data.task_gradient.setZero();
  bool tool_terms = false;
  double total = 0.0;
  const Eigen::Vector3d& y = data.tool_position;
  Eigen::Vector3d g;
  for (std::size_t t = 0; t < objective.terms.size(); ++t) {
    const Term& term = objective.terms[t];
    double v = 0.0;
    bool at_tool = true;
    switch (term.kind) {
      case TermKind::kEndpointQuadratic:
        if (term.space == Space::kJoint) {
          v = detail::endpoint_joint(term, objective, q, data.gradient);
          at_tool = false;
        } else {
          v = detail::endpoint_task(term, objective, y, g);
        }
        break;
      case TermKind::kImpedance:
        v = detail::impedance(term, objective, y, g);
        break;
      case TermKind::kCurveTrace:
        v = detail::curve_trace(term, objective, y, g);
        break;
      case TermKind::kNavigation:
        v = detail::navigation(term, objective, y, g);
        break;
      case TermKind::kObstacleNewton:
      case TermKind::kObstacleFiras:
        v = obstacle_term(objective, data, t);
        at_tool = false;  // obstacle_term adds its own point gradients
        tool_terms = true;
        break;
      case TermKind::kJointLimit:
        v = detail::joint_limit(term, model, q, data.gradient);
        at_tool = false;
        break;
    }
    if (at_tool) {
      tool_terms = true;
      data.task_gradient += g;
      add_point_gradient(data, objective.tool.body, y, g);
    }
    data.term_values[t] = v;
    total += v;
  }

  // Subtree sums (children have higher indices than their parents), then the joint projection.
  for (int i = n - 1; i >= 0; --i) {
    const int parent = model.bodies[static_cast<std::size_t>(i)].parent;
    if (parent >= 0) {
      data.body_force[static_cast<std::size_t>(parent)] +=
          data.body_force[static_cast<std::size_t>(i)];
      data.body_moment[static_cast<std::size_t>(parent)] +=
          data.body_moment[static_cast<std::size_t>(i)];
    }
  }
  for (int i = 0; i < n; ++i) {
    const auto b = static_cast<std::size_t>(i);
    const model::Joint& joint = model.bodies[b].joint;
    const Eigen::Isometry3d& t = frames[b];
    const Eigen::Vector3d z = t.linear() * joint.axis;
    if (joint.type == model::JointType::kRevolute) {
      data.gradient[i] += z.dot(data.body_moment[b] - t.translation().cross(data.body_force[b]));
    } else {
      data.gradient[i] += z.dot(data.body_force[b]);
    }
  }

  if (!tool_terms) data.task_gradient.setConstant(std::numeric_limits<double>::quiet_NaN());
  const GoalKind gk = objective.goal_kind;
  if (gk == GoalKind::kTaskPosition || gk == GoalKind::kTaskPose ||
      gk == GoalKind::kJointAndTaskPosition) {
    data.goal_error = (y - objective.goal_position).norm();
  } else if (gk == GoalKind::kJoint) {
    data.goal_error = (q - objective.q_goal).norm();
  } else {
    data.goal_error = std::numeric_limits<double>::quiet_NaN();
  }
  data.value = total;
  return total;
}

double evaluate_point(const Objective& objective, const Eigen::Vector3d& y,
                      Eigen::Vector3d& gradient) {
  gradient.setZero();
  double total = 0.0;
  Eigen::Vector3d g;
  for (const Term& term : objective.terms) {
    switch (term.kind) {
      case TermKind::kEndpointQuadratic:
        if (term.space != Space::kTask) continue;
        total += detail::endpoint_task(term, objective, y, g);
        gradient += g;
        break;
      case TermKind::kImpedance:
        total += detail::impedance(term, objective, y, g);
        gradient += g;
        break;
      case TermKind::kCurveTrace:
        total += detail::curve_trace(term, objective, y, g);
        gradient += g;
        break;
      case TermKind::kNavigation:
        total += detail::navigation(term, objective, y, g);
        gradient += g;
        break;
      case TermKind::kObstacleNewton:
      case TermKind::kObstacleFiras: {
        const int id = static_cast<int>(term.params[0]);
        for (const Obstacle& o : objective.obstacles) {
          if (id != -1 && o.id != id) continue;
          total += term.kind == TermKind::kObstacleNewton
                       ? detail::newton(term, o, y, g)
                       : detail::firas(term, surface_distance(o, y), 0.0, g);
          gradient += g;
        }
        break;
      }
      case TermKind::kJointLimit:
        break;
    }
  }
  return total;
}

}  // namespace arm::task
