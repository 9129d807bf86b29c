// Inverse kinematics for task-space goals: damped least squares from an initial guess, then from
// reproducible random restarts within the joint limits; solutions that collide are rejected.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>

#include "arm/model/model.hpp"
#include "arm/planner/collision_checker.hpp"

namespace arm::planner {

/// A tool point (a point fixed in a frame) to bring to a position, optionally with the frame's
/// orientation.
struct TaskGoal {
  int frame = -1;                                   ///< index into model.frames; -1: end effector
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< [m] tool point in that frame
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] goal, base frame
  std::optional<Eigen::Quaterniond> orientation;       ///< goal orientation of the frame
};

struct IkOptions {
  int restarts = 50;                    ///< random restarts after the initial guess
  int iterations = 150;                 ///< damped least-squares steps per start
  double damping = 0.05;                ///< lambda of (J J' + lambda^2 I)^-1 [m]
  double max_step = 0.3;                ///< [rad] largest joint step per iteration (norm)
  double position_tolerance = 1e-4;     ///< [m]
  double orientation_tolerance = 1e-3;  ///< [rad]
  std::uint32_t seed = 1;               ///< of the random restarts
};

enum class IkStatus { kFound, kAllCollide, kUnreachable };

struct IkResult {
  IkStatus status = IkStatus::kUnreachable;
  Eigen::VectorXd q;        ///< the solution (kFound)
  int converged = 0;        ///< starts that reached the goal (colliding ones included)
  int attempts = 0;         ///< starts tried
  double best_error = 0.0;  ///< [m] smallest position error reached over all starts
  std::string reason;       ///< what failed, human-readable ("" when found)
};

/// Solves for q within the joint limits with the tool point at the goal and not in collision
/// (checker.is_valid). Starts from `initial_guess` (clamped into the limits), then from uniform
/// random configurations. Deterministic given options.seed.
IkResult solve_ik(const model::Model& model, CollisionChecker& checker, const TaskGoal& goal,
                  const Eigen::VectorXd& initial_guess, const IkOptions& options = {});

/// The position of the tool point and the Jacobian of (point velocity, frame angular velocity)
/// with respect to q, base-frame axes (6 x n).
void tool_point_jacobian(const model::Model& model,
                         const std::vector<Eigen::Isometry3d>& world_T_body, int frame,
                         const Eigen::Vector3d& point, Eigen::Vector3d& position,
                         Eigen::Matrix3d& rotation, Eigen::MatrixXd& jacobian);

}  // namespace arm::planner
