// The pure parts of <prefix>/PARAMETER_ESTIMATE and of the controller's model error, kept out of
// the node so that they are tested without a bus:
//   controller_belief     the controller's own model from the robot file's and a ModelError
//   truth_model           the robot file's model plus the payload the plant announces
//   estimate_against      a law's ParameterEstimate with the truth of another robot (error_norm)
//   fill_parameter_estimate / parameter_estimate_problem   to and from parameter_estimate_t
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "arm/controller/control_law.hpp"
#include "arm/model/model.hpp"
#include "arm_msgs/parameter_estimate_t.hpp"
#include "controller_config.hpp"  // ModelError

namespace arm::controller {

/// The controller's model: `robot` with the error applied. Throws std::invalid_argument naming
/// the field for a non-finite or out-of-range value (scale <= 0, mass < 0).
model::Model controller_belief(const model::Model& robot, const ModelError& error);

/// The plant's true model as the controller can know it: the robot file's model with the
/// announced payload (plant_payload_t) on the last body. Throws std::invalid_argument for a
/// negative or non-finite mass or a non-finite com.
model::Model truth_model(const model::Model& robot, double payload_mass,
                         const Eigen::Vector3d& payload_com);

/// `estimate` with its truth replaced by `truth` (the law's parameter_truth() of another robot,
/// nullopt: none) and error_norm recomputed as |p-hat - p| over the adapted entries. A truth of
/// the wrong size counts as none.
ParameterEstimate estimate_against(ParameterEstimate estimate,
                                   const std::optional<Eigen::VectorXd>& truth);

/// Fills every field of `out` (header included) from a law's estimate.
void fill_parameter_estimate(arm_msgs::parameter_estimate_t& out, std::int64_t utime,
                             std::int64_t sender_id, std::int64_t seq, const std::string& law,
                             std::int64_t state_seq, std::int64_t state_sender_id,
                             const ParameterEstimate& estimate, double payload_mass);

/// Why a decoded parameter_estimate_t is not one a controller would send (array sizes against
/// num_entries, non-finite estimate, a truth or error norm that contradicts its flag, a negative
/// error norm or intervention count), or nullopt.
std::optional<std::string> parameter_estimate_problem(const arm_msgs::parameter_estimate_t& m);

}  // namespace arm::controller
