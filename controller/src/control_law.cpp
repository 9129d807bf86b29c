#include "arm/controller/control_law.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "arm/model/dynamics.hpp"

namespace arm::controller {

// ---------------------------------------------------------------------------------------------
// Parameters

double Parameters::scalar(const std::string& name) const { return matrix(name)(0, 0); }

Eigen::VectorXd Parameters::vector(const std::string& name) const {
  const Eigen::MatrixXd& m = matrix(name);
  if (m.cols() == 1) return m.col(0);
  return m.diagonal();
}

const Eigen::MatrixXd& Parameters::matrix(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) throw ControlError(fmt::format("no parameter '{}'", name));
  return it->second;
}

// ---------------------------------------------------------------------------------------------
// Validation

namespace {

std::string range_text(const ParameterSpec& s) {
  return fmt::format("{}{}, {}] {}", s.lower_exclusive ? "(" : "[", s.lower, s.upper, s.unit);
}

bool in_range(const ParameterSpec& s, double v) {
  const bool above = s.lower_exclusive ? v > s.lower : v >= s.lower;
  return above && v <= s.upper;
}

ConfigureResult refuse(std::string reason) { return {false, std::move(reason)}; }

}  // namespace

namespace {

// "kp[2]" -> ("kp", 2); anything else -> (key, -1). -2 marks a malformed index.
std::pair<std::string, long> split_index(const std::string& key) {
  const auto open = key.find('[');
  if (open == std::string::npos || key.back() != ']') return {key, -1};
  const std::string digits = key.substr(open + 1, key.size() - open - 2);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos ||
      digits.size() > 6) {
    return {key.substr(0, open), -2};
  }
  return {key.substr(0, open), std::stol(digits)};
}

}  // namespace

ConfigureResult validate_parameters(const std::string& law, const std::vector<ParameterSpec>& specs,
                                    const ParameterValues& given, int dof, Parameters& out) {
  // Merge "name[j]" entries (one joint of a per-joint parameter) into "name".
  ParameterValues values;
  std::map<std::string, std::vector<std::pair<long, std::vector<double>>>> indexed;
  for (const auto& [key, v] : given) {
    const auto [base, index] = split_index(key);
    if (index == -1) {
      values[key] = v;
      continue;
    }
    const ParameterSpec* spec = nullptr;
    for (const auto& s : specs) spec = s.name == base ? &s : spec;
    if (spec == nullptr || spec->shape != ParameterShape::kPerJoint) {
      return refuse(
          fmt::format("parameter '{}': law '{}' has no per-joint parameter '{}'", key, law, base));
    }
    if (index < 0 || index >= dof) {
      return refuse(fmt::format("parameter '{}': joint index {} (key '{}') must be 0 to {}", base,
                                index, key, dof - 1));
    }
    indexed[base].emplace_back(index, v);
  }
  for (const auto& [base, entries] : indexed) {
    const ParameterSpec* spec = nullptr;
    for (const auto& s : specs) spec = s.name == base ? &s : spec;
    if (spec == nullptr) continue;  // cannot happen: checked above
    std::vector<double> merged =
        values.count(base) != 0 ? values[base] : std::vector<double>{spec->default_value};
    if (merged.size() == 1) merged.assign(static_cast<std::size_t>(dof), merged[0]);
    if (merged.size() != static_cast<std::size_t>(dof)) continue;  // refused below, by size
    for (const auto& [index, v] : entries) {
      if (v.size() != 1) {
        return refuse(
            fmt::format("parameter '{}[{}]' takes 1 value, got {}", base, index, v.size()));
      }
      merged[static_cast<std::size_t>(index)] = v[0];
    }
    values[base] = merged;
  }
  for (const auto& [name, v] : values) {
    bool known = false;
    for (const auto& s : specs) known = known || s.name == name;
    if (!known) {
      std::string list;
      for (const auto& s : specs) list += (list.empty() ? "" : ", ") + s.name;
      return refuse(fmt::format("law '{}' has no parameter '{}' (its parameters: {})", law, name,
                                list.empty() ? "none" : list));
    }
  }
  Parameters result;
  for (const auto& s : specs) {
    const auto it = values.find(s.name);
    std::vector<double> v = it == values.end() ? std::vector<double>{s.default_value} : it->second;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) {
        return refuse(fmt::format("parameter '{}'[{}] is not finite: {}", s.name, i, v[i]));
      }
    }
    const auto n = static_cast<std::size_t>(dof);
    switch (s.shape) {
      case ParameterShape::kScalar: {
        if (v.size() != 1) {
          return refuse(fmt::format("parameter '{}' takes 1 value, got {}", s.name, v.size()));
        }
        if (!in_range(s, v[0])) {
          return refuse(fmt::format("parameter '{}' = {} is outside its range {}", s.name, v[0],
                                    range_text(s)));
        }
        result.set(s.name, Eigen::MatrixXd::Constant(1, 1, v[0]));
        break;
      }
      case ParameterShape::kPerJoint: {
        if (v.size() == 1) v.assign(n, v[0]);
        if (v.size() != n) {
          return refuse(fmt::format("parameter '{}' takes 1 or {} values (one per joint), got {}",
                                    s.name, n, v.size()));
        }
        for (std::size_t i = 0; i < n; ++i) {
          if (!in_range(s, v[i])) {
            return refuse(fmt::format("parameter '{}'[{}] = {} is outside its range {}", s.name, i,
                                      v[i], range_text(s)));
          }
        }
        result.set(s.name, Eigen::Map<const Eigen::VectorXd>(v.data(), dof));
        break;
      }
      case ParameterShape::kMatrix: {
        Eigen::MatrixXd m;
        if (v.size() == 1) {
          m = v[0] * Eigen::MatrixXd::Identity(dof, dof);
        } else if (v.size() == n) {
          m = Eigen::Map<const Eigen::VectorXd>(v.data(), dof).asDiagonal();
        } else if (v.size() == n * n) {
          m = Eigen::Map<
              const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              v.data(), dof, dof);
        } else {
          return refuse(fmt::format(
              "parameter '{}' takes 1 (times I), {} (diagonal) or {} (row major) values, got {}",
              s.name, n, n * n, v.size()));
        }
        // Symmetric to rounding: relative to the largest entry.
        const double scale = std::max(m.cwiseAbs().maxCoeff(), 1e-300);
        if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
          return refuse(fmt::format("parameter '{}' is not a symmetric matrix", s.name));
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (m + m.transpose()));
        const double lo = eig.eigenvalues().minCoeff();
        const double hi = eig.eigenvalues().maxCoeff();
        if (s.lower >= 0.0 && !(lo > 0.0)) {
          return refuse(fmt::format(
              "parameter '{}' is not positive definite (smallest eigenvalue {})", s.name, lo));
        }
        if (!in_range(s, lo) || !in_range(s, hi)) {
          return refuse(
              fmt::format("parameter '{}' has eigenvalues in [{}, {}], outside its range {}",
                          s.name, lo, hi, range_text(s)));
        }
        result.set(s.name, m);
        break;
      }
    }
  }
  out = std::move(result);
  return {};
}

// ---------------------------------------------------------------------------------------------
// ControlLaw

ConfigureResult ControlLaw::configure(const ControlContext& context,
                                      const ParameterValues& values) {
  // A refused configuration leaves the law as it was (configured or not).
  const int dof = context.model.dof();
  if (dof < 1) return refuse(fmt::format("law '{}': the model has no joints", name()));
  if (!(context.dt > 0.0) || !std::isfinite(context.dt)) {
    return refuse(
        fmt::format("law '{}': control period dt = {} s must be positive", name(), context.dt));
  }
  if (context.torque_limit.size() != 0 && context.torque_limit.size() != dof) {
    return refuse(fmt::format("law '{}': torque_limit has {} entries, the robot {} joints", name(),
                              context.torque_limit.size(), dof));
  }
  if (context.robot_model && context.robot_model->dof() != dof) {
    return refuse(fmt::format("law '{}': the robot model has {} joints, the controller's {}",
                              name(), context.robot_model->dof(), dof));
  }
  Parameters parameters;
  ConfigureResult r = validate_parameters(name(), parameter_specs(), values, dof, parameters);
  if (!r.ok) return r;

  ControlContext old_context = std::move(context_);
  Parameters old_parameters = std::move(parameters_);
  std::optional<model::Data> old_data = std::move(data_);
  std::optional<model::Data> old_robot_data = std::move(robot_data_);
  const bool was_configured = configured_;

  context_ = context;
  parameters_ = std::move(parameters);
  data_.emplace(context_.model);
  robot_data_.reset();
  if (context_.robot_model) robot_data_.emplace(*context_.robot_model);
  r = on_configure();
  if (!r.ok) {
    context_ = std::move(old_context);
    parameters_ = std::move(old_parameters);
    data_ = std::move(old_data);
    robot_data_ = std::move(old_robot_data);
    configured_ = was_configured;
    return r;
  }
  configured_ = true;
  active_ = false;
  return r;
}

void ControlLaw::check_inputs(const JointState& state, const Reference& reference,
                              const char* what) const {
  if (!configured_) throw ControlError(fmt::format("law '{}': {} before configure", name(), what));
  const auto n = context_.model.dof();
  const auto check = [&](const Eigen::VectorXd& v, const char* field, bool may_be_empty) {
    if (may_be_empty && v.size() == 0) return;
    if (v.size() != n) {
      throw ControlError(fmt::format("law '{}': {} has {} entries, the robot {} joints", name(),
                                     field, v.size(), n));
    }
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(v[i])) {
        throw ControlError(
            fmt::format("law '{}': {}[{}] is not finite: {}", name(), field, i, v[i]));
      }
    }
  };
  check(state.q, "state.q", false);
  check(state.qd, "state.qd", false);
  check(reference.q, "reference.q", false);
  check(reference.qd, "reference.qd", true);
  check(reference.qdd, "reference.qdd", true);
  if (!std::isfinite(state.time)) throw ControlError(fmt::format("law '{}': time", name()));
}

void ControlLaw::activate(const JointState& state, const Reference& reference) {
  check_inputs(state, reference, "activate");
  on_activate(state, reference);
  active_ = true;
}

Eigen::VectorXd ControlLaw::compute(const JointState& state, const Reference& reference) {
  check_inputs(state, reference, "compute");
  if (!active_) throw ControlError(fmt::format("law '{}': compute before activate", name()));
  return on_compute(state, reference);
}

LyapunovReport ControlLaw::lyapunov(const JointState& state, const Reference& reference) {
  check_inputs(state, reference, "lyapunov");
  LyapunovReport r = on_lyapunov(state, reference);
  if (r.certified) r.reason.clear();
  return r;
}

ConfigureResult ControlLaw::update_robot_model(const model::Model& robot) {
  if (!configured_) return refuse(fmt::format("law '{}': robot model before configure", name()));
  if (robot.dof() != context_.model.dof()) {
    return refuse(fmt::format("law '{}': the robot model has {} joints, the controller's {}",
                              name(), robot.dof(), context_.model.dof()));
  }
  context_.robot_model = robot;
  robot_data_.emplace(*context_.robot_model);
  on_robot_model();
  return {};
}

double CertificateEnvelope::at(double t) const {
  return std::exp(-decay_rate * t) * chi + ultimate;
}

}  // namespace arm::controller
