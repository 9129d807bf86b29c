// Forward kinematics g(q) (Koditschek (1987), sec. 3.1.2: g(q) = 0F1(q1) 1F2(q2) ... n-1Fn(qn)),
// the end-effector Jacobian and the velocity-product term J'(q,q') q'.
#pragma once

#include <Eigen/Core>

#include "arm/model/data.hpp"
#include "arm/model/model.hpp"

namespace arm::model {

/// Frames of every body in the base frame; fills data.world_T_body and returns it.
const std::vector<Eigen::Isometry3d>& forward_kinematics(const Model& model, Data& data,
                                                         const Eigen::VectorXd& q);

/// Pose of any named frame (index into model.frames) in the base frame.
Eigen::Isometry3d frame_pose(const Model& model, Data& data, const Eigen::VectorXd& q, int frame);

/// End-effector pose g(q) in the base frame.
Eigen::Isometry3d end_effector_pose(const Model& model, Data& data, const Eigen::VectorXd& q);

/// Geometric Jacobian of the end-effector frame, base-frame axes: rows 0-2 map q' to the
/// linear velocity of the end-effector origin [m/s], rows 3-5 to its angular velocity [rad/s].
const Eigen::MatrixXd& end_effector_jacobian(const Model& model, Data& data,
                                             const Eigen::VectorXd& q);

/// Position Jacobian of a point fixed to a body: the 3 x dof matrix that maps q' to the
/// velocity [m/s] (base-frame axes) of the point `offset_in_body` [m] (body frame) on body
/// `body` (-1 = the fixed base: all zeros). Reads data.world_T_body, so call
/// forward_kinematics first; allocates nothing. Throws ModelError if `out` is not 3 x dof or
/// `body` is out of range.
void point_jacobian(const Model& model, const Data& data, int body,
                    const Eigen::Vector3d& offset_in_body, Eigen::Ref<Eigen::MatrixXd> out);

/// J'(q, q') q': the end-effector acceleration at q'' = 0 (linear [m/s^2], angular
/// [rad/s^2], base-frame axes), so that a_ee = J q'' + J' q'.
Vector6d jacobian_dot_times_velocity(const Model& model, Data& data, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& qd);

}  // namespace arm::model
