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

/// Why the model is not Koditschek (1987)'s LTI arm of 2.1 (M q'' = tau with constant M and no
/// gravity torque), checked at reproducible random sample configurations inside the joint limits;
/// nullopt if it is.
std::optional<std::string> not_lti_reason(const model::Model& model, model::Data& data);

/// Why the model has a gravity torque (sampled as above); nullopt if k(q) = 0 everywhere sampled.
std::optional<std::string> gravity_reason(const model::Model& model, model::Data& data);

/// The sampled hypothesis checks below compare the law's model with the robot's at q = 0 and
/// kHypothesisSamples reproducible random configurations drawn uniformly inside the joint limits
/// (infinite limits clamped to [-pi, pi]), once at configure() and after each update_robot_model(),
/// never per cycle. Two torques agree when they differ by at most
///   kTorqueAbsolute + kTorqueRelative * (the largest |entry| of the robot's at that q)   [N m]
/// and two inertia matrices when they differ by at most kTorqueRelative of the robot's largest
/// entry: rounding of the RNEA and CRBA is ~1e-15 of the entries, and an error at the tolerance
/// moves a PD rest point by 1e-9 |k| / lambda_min(K1), far below any error a certificate is about,
/// while a payload or a parameter error of a real arm differs by many orders more.
inline constexpr int kHypothesisSamples = 64;
inline constexpr double kTorqueAbsolute = 1e-9;  // [N m]
inline constexpr double kTorqueRelative = 1e-9;  // [-]

/// Why the law's gravity torque k-hat(q) differs from the robot's k(q) somewhere in the joint
/// range (the largest difference over the samples, where and by how much); nullopt if they agree
/// everywhere sampled or there is no robot model.
std::optional<std::string> gravity_differs_over_range(const ControlContext& context);

/// Why the law's dynamics differ from the robot's: M(q), k(q) or the Coriolis term B(q, u) u
/// (one reproducible random unit velocity u per sample), over the samples as above; nullopt if they
/// agree or there is no robot model. What "exact model" means for the laws that cancel the
/// dynamics.
std::optional<std::string> dynamics_differ_over_range(const ControlContext& context);

/// The model whose M the theorem's V uses: the robot's when the context has one, else the law's.
const model::Model& arm_model(const ControlContext& context);
/// Which M the reported V uses, for the report's equation text: "M of the robot model" or
/// "M-hat of the controller's model (no robot model given)".
std::string inertia_used(const ControlContext& context);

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
