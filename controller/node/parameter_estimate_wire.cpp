#include "parameter_estimate_wire.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "arm/model/parameters.hpp"

namespace arm::controller {

model::Model controller_belief(const model::Model& robot, const ModelError& error) {
  if (!std::isfinite(error.scale) || !(error.scale > 0.0)) {
    throw std::invalid_argument(
        fmt::format("model_error.scale must be a finite number > 0, got {}", error.scale));
  }
  if (!std::isfinite(error.payload_mass) || error.payload_mass < 0.0) {
    throw std::invalid_argument(fmt::format(
        "model_error.payload_mass must be a finite number >= 0 kg, got {}", error.payload_mass));
  }
  if (!error.payload_com.allFinite()) {
    throw std::invalid_argument("model_error.payload_com has a non-finite entry");
  }
  if (error.none()) return robot;
  model::Model scaled = model::with_parameters(robot, error.scale * model::parameters(robot));
  return model::with_point_mass(scaled, scaled.dof() - 1, error.payload_mass, error.payload_com);
}

model::Model truth_model(const model::Model& robot, double payload_mass,
                         const Eigen::Vector3d& payload_com) {
  if (!std::isfinite(payload_mass) || payload_mass < 0.0 || !payload_com.allFinite()) {
    throw std::invalid_argument(
        fmt::format("payload {} kg at ({}, {}, {}) m is not a finite mass >= 0 at a finite point",
                    payload_mass, payload_com.x(), payload_com.y(), payload_com.z()));
  }
  if (payload_mass == 0.0) return robot;
  return model::with_point_mass(robot, robot.dof() - 1, payload_mass, payload_com);
}

ParameterEstimate estimate_against(ParameterEstimate estimate,
                                   const std::optional<Eigen::VectorXd>& truth) {
  estimate.truth.reset();
  estimate.error_norm.reset();
  if (!truth || truth->size() != estimate.estimate.size()) return estimate;
  estimate.truth = *truth;
  double sum = 0.0;
  for (Eigen::Index i = 0; i < truth->size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const bool adapted = k < estimate.adapted.size() ? estimate.adapted[k] : true;
    if (!adapted) continue;
    const double d = estimate.estimate[i] - (*truth)[i];
    sum += d * d;
  }
  estimate.error_norm = std::sqrt(sum);
  return estimate;
}

void fill_parameter_estimate(arm_msgs::parameter_estimate_t& out, std::int64_t utime,
                             std::int64_t sender_id, std::int64_t seq, const std::string& law,
                             std::int64_t state_seq, std::int64_t state_sender_id,
                             const ParameterEstimate& estimate, double payload_mass) {
  const auto n = static_cast<std::size_t>(estimate.estimate.size());
  out.utime = utime;
  out.sender_id = sender_id;
  out.seq = seq;
  out.law_name = law;
  out.state_seq = state_seq;
  out.state_sender_id = state_sender_id;
  out.num_entries = static_cast<std::int32_t>(n);
  out.names.assign(n, "");
  out.units.assign(n, "");
  out.estimate.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.truth.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.adapted.assign(n, false);
  const bool truth = estimate.truth && static_cast<std::size_t>(estimate.truth->size()) == n;
  for (std::size_t i = 0; i < n; ++i) {
    const auto e = static_cast<Eigen::Index>(i);
    if (i < estimate.names.size()) out.names[i] = estimate.names[i];
    if (i < estimate.units.size()) out.units[i] = estimate.units[i];
    out.estimate[i] = estimate.estimate[e];
    if (truth) out.truth[i] = (*estimate.truth)[e];
    out.adapted[i] = i < estimate.adapted.size() ? estimate.adapted[i] : true;
  }
  out.has_truth = truth;
  const bool norm = truth && estimate.error_norm.has_value();
  out.has_error_norm = norm;
  out.error_norm = norm ? *estimate.error_norm : std::numeric_limits<double>::quiet_NaN();
  out.interventions = estimate.interventions;
  out.payload_mass = payload_mass;
}

std::optional<std::string> parameter_estimate_problem(const arm_msgs::parameter_estimate_t& m) {
  if (m.num_entries < 0) return fmt::format("num_entries is {} (negative)", m.num_entries);
  const auto n = static_cast<std::size_t>(m.num_entries);
  if (m.names.size() != n || m.units.size() != n || m.estimate.size() != n || m.truth.size() != n ||
      m.adapted.size() != n) {
    return fmt::format("an array's length differs from num_entries = {}", n);
  }
  if (m.law_name.empty()) return std::string("law_name is empty");
  for (std::size_t i = 0; i < n; ++i) {
    if (m.names[i].empty()) return fmt::format("names[{}] is empty", i);
    if (!std::isfinite(m.estimate[i]))
      return fmt::format("estimate[{}] ({}) is {}", i, m.names[i], m.estimate[i]);
    if ((m.has_truth != 0) != std::isfinite(m.truth[i])) {
      return fmt::format("truth[{}] is {} but has_truth is {}", i, m.truth[i], m.has_truth != 0);
    }
  }
  if (m.has_error_norm != 0 && m.has_truth == 0)
    return std::string("has_error_norm without has_truth");
  if ((m.has_error_norm != 0) != std::isfinite(m.error_norm)) {
    return fmt::format("error_norm is {} but has_error_norm is {}", m.error_norm,
                       m.has_error_norm != 0);
  }
  if (m.has_error_norm != 0 && m.error_norm < 0.0)
    return fmt::format("error_norm {} is negative", m.error_norm);
  if (m.interventions < 0) return fmt::format("interventions {} is negative", m.interventions);
  if (!std::isfinite(m.payload_mass) || m.payload_mass < 0.0)
    return fmt::format("payload_mass {} is not a finite number >= 0", m.payload_mass);
  return std::nullopt;
}

}  // namespace arm::controller
