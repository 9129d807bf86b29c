// The plant's own safe law, applied when the watchdog finds commands stale or a controller
// disarms: a damped hold at the position where it engaged, with gravity held where the model
// allows (Koditschek (1987), eq. 20 with the hold position as goal:
// u = k(q) - kp (q - q_hold) - kd q').
#pragma once

#include <Eigen/Core>

#include "arm/model/data.hpp"
#include "arm/model/model.hpp"
#include "arm/plant/plant_options.hpp"

namespace arm::plant {

/// Joint torque [N m] of the fallback, clipped to each joint's effort limit.
Eigen::VectorXd fallback_torque(const model::Model& model, model::Data& data,
                                const FallbackOptions& gains, const Eigen::VectorXd& q_hold,
                                const Eigen::VectorXd& q, const Eigen::VectorXd& qd);

}  // namespace arm::plant
