// Damped least squares (Wampler 1986; Nakamura and Hanafusa 1986): dq = J' (J J' + l^2 I)^-1 e,
// with the step clipped and q clamped into the joint limits after each step.
#include "arm/planner/ik.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <random>

#include "arm/model/data.hpp"
#include "arm/model/kinematics.hpp"

namespace arm::planner {

void tool_point_jacobian(const model::Model& model,
                         const std::vector<Eigen::Isometry3d>& world_T_body, int frame,
                         const Eigen::Vector3d& point, Eigen::Vector3d& position,
                         Eigen::Matrix3d& rotation, Eigen::MatrixXd& jacobian) {
  const model::Frame& f = model.frames.at(static_cast<std::size_t>(frame));
  const Eigen::Isometry3d world_T_frame =
      (f.body < 0 ? Eigen::Isometry3d::Identity()
                  : world_T_body[static_cast<std::size_t>(f.body)]) *
      f.offset;
  position = world_T_frame * point;
  rotation = world_T_frame.linear();
  jacobian.setZero(6, model.dof());
  // Joint k moves the point when body k is the frame's body or one of its ancestors; its axis
  // passes through body k's origin (the body frame is the joint frame times the motion).
  for (int k = f.body; k >= 0; k = model.bodies[static_cast<std::size_t>(k)].parent) {
    const auto& body = model.bodies[static_cast<std::size_t>(k)];
    const Eigen::Isometry3d& t = world_T_body[static_cast<std::size_t>(k)];
    const Eigen::Vector3d axis = t.linear() * body.joint.axis;
    if (body.joint.type == model::JointType::kPrismatic) {
      jacobian.block<3, 1>(0, k) = axis;
    } else {
      jacobian.block<3, 1>(0, k) = axis.cross(position - t.translation());
      jacobian.block<3, 1>(3, k) = axis;
    }
  }
}

namespace {

Eigen::VectorXd clamp_to_limits(const model::Model& model, Eigen::VectorXd q) {
  for (int i = 0; i < model.dof(); ++i) {
    const auto& joint = model.bodies[static_cast<std::size_t>(i)].joint;
    q[i] = std::clamp(q[i], joint.lower, joint.upper);
  }
  return q;
}

}  // namespace

IkResult solve_ik(const model::Model& model, CollisionChecker& checker, const TaskGoal& goal,
                  const Eigen::VectorXd& initial_guess, const IkOptions& options) {
  IkResult result;
  const int n = model.dof();
  const int frame = goal.frame < 0 ? model.end_effector : goal.frame;
  const bool pose = goal.orientation.has_value();
  const int rows = pose ? 6 : 3;
  model::Data data(model);
  Eigen::Vector3d position;
  Eigen::Matrix3d rotation;
  Eigen::MatrixXd jacobian(6, n);
  Eigen::VectorXd error(rows);
  const Eigen::Matrix3d goal_rotation =
      pose ? goal.orientation->normalized().toRotationMatrix() : Eigen::Matrix3d::Identity();
  std::mt19937 rng(options.seed);
  result.best_error = std::numeric_limits<double>::infinity();

  for (int attempt = 0; attempt <= options.restarts; ++attempt) {
    Eigen::VectorXd q(n);
    if (attempt == 0 && initial_guess.size() == n && initial_guess.allFinite()) {
      q = clamp_to_limits(model, initial_guess);
    } else {
      for (int i = 0; i < n; ++i) {
        const auto& joint = model.bodies[static_cast<std::size_t>(i)].joint;
        const double lo = std::isfinite(joint.lower) ? joint.lower : -M_PI;
        const double hi = std::isfinite(joint.upper) ? joint.upper : M_PI;
        q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
    }
    ++result.attempts;
    for (int it = 0; it <= options.iterations; ++it) {
      const auto& world_T_body = model::forward_kinematics(model, data, q);
      tool_point_jacobian(model, world_T_body, frame, goal.point, position, rotation, jacobian);
      error.head<3>() = goal.position - position;
      double rotation_error = 0.0;
      if (pose) {
        const Eigen::AngleAxisd delta(goal_rotation * rotation.transpose());
        error.tail<3>() = delta.angle() * delta.axis();
        rotation_error = std::abs(delta.angle());
      }
      const double position_error = error.head<3>().norm();
      result.best_error = std::min(result.best_error, position_error);
      if (position_error <= options.position_tolerance &&
          rotation_error <= options.orientation_tolerance) {
        ++result.converged;
        if (checker.is_valid(q)) {
          result.status = IkStatus::kFound;
          result.q = q;
          return result;
        }
        break;  // a colliding solution: try another start
      }
      if (it == options.iterations) break;
      const Eigen::MatrixXd j = jacobian.topRows(rows);
      Eigen::MatrixXd jjt = j * j.transpose();
      jjt.diagonal().array() += options.damping * options.damping;
      Eigen::VectorXd step = j.transpose() * jjt.ldlt().solve(error);
      const double norm = step.norm();
      if (norm > options.max_step) step *= options.max_step / norm;
      q = clamp_to_limits(model, q + step);
    }
  }
  if (result.converged > 0) {
    result.status = IkStatus::kAllCollide;
    result.reason =
        fmt::format("every inverse-kinematics solution collides ({} solutions found in {} starts)",
                    result.converged, result.attempts);
  } else {
    result.status = IkStatus::kUnreachable;
    result.reason = fmt::format(
        "inverse kinematics found no configuration within the joint limits that reaches the "
        "goal ({} starts; closest position error {:.3g} m)",
        result.attempts, result.best_error);
  }
  return result;
}

}  // namespace arm::planner
