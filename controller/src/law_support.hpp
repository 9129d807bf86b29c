// Helpers shared by the laws (internal to arm_controller).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "arm/controller/control_law.hpp"

namespace arm::controller::detail {

/// reference.qd / qdd, or zero when empty.
Eigen::VectorXd reference_velocity(const Reference& reference, int dof);
Eigen::VectorXd reference_acceleration(const Reference& reference, int dof);
/// True if the reference is a set point (velocity and acceleration zero or absent).
bool is_set_point(const Reference& reference);

/// Why the model is not the seed's LTI arm of 2.1 (M q'' = tau with constant M and no gravity
/// torque), checked at seeded sample configurations inside the joint limits; nullopt if it is.
std::optional<std::string> not_lti_reason(const model::Model& model, model::Data& data);

/// Why the model has a gravity torque (sampled as above); nullopt if k(q) = 0 everywhere sampled.
std::optional<std::string> gravity_reason(const model::Model& model, model::Data& data);

/// Why the controller's model differs from the robot's (inertial parameters or gravity vector);
/// nullopt if context.robot_model is absent or equal.
std::optional<std::string> model_mismatch_reason(const ControlContext& context);

/// Why the controller's gravity torque k-hat(q) differs from the robot's at q (robot_data: a
/// workspace for context.robot_model); nullopt if equal
/// (to 1e-9 relative) or if there is no robot model.
std::optional<std::string> gravity_mismatch_reason(const ControlContext& context, model::Data& data,
                                                   model::Data& robot_data,
                                                   const Eigen::VectorXd& q);

/// "[a, b, c]" with 4 significant digits.
std::string format_vector(const Eigen::VectorXd& v);

// The laws, one file each.
std::unique_ptr<ControlLaw> make_open_loop_impulse();
std::unique_ptr<ControlLaw> make_pd_setpoint();
std::unique_ptr<ControlLaw> make_pd_gravity();
std::unique_ptr<ControlLaw> make_pole_placement();
std::unique_ptr<ControlLaw> make_computed_torque();
std::unique_ptr<ControlLaw> make_inverse_dynamics_pd();
std::unique_ptr<ControlLaw> make_pd_tracking();
std::unique_ptr<ControlLaw> make_inertia_square_root();
std::unique_ptr<ControlLaw> make_resolved_acceleration();
std::unique_ptr<ControlLaw> make_gradient();

}  // namespace arm::controller::detail
