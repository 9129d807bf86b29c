#include "adaptive_support.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

#include "arm/model/dynamics.hpp"
#include "arm/model/parameters.hpp"

namespace arm::controller::detail {

Eigen::MatrixXd gravity_regressor(const model::Model& model, model::Data& data,
                                  const Eigen::VectorXd& q) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(q.size());
  return model::regressor(model, data, q, zero, zero);
}

Eigen::MatrixXd slotine_li_regressor(const model::Model& model, model::Data& data,
                                     const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                     const Eigen::VectorXd& v, const Eigen::VectorXd& a) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(q.size());
  Eigen::MatrixXd y = model::regressor(model, data, q, zero, a);  // M a + k
  Eigen::MatrixXd c = model::regressor(model, data, q, qd + v, zero);
  c -= model::regressor(model, data, q, qd, zero);
  c -= model::regressor(model, data, q, v, zero);
  c += model::regressor(model, data, q, zero, zero);
  y += 0.5 * c;
  return y;
}

Eigen::VectorXd christoffel_product(const model::Model& model, model::Data& data,
                                    const Eigen::VectorXd& q, const Eigen::VectorXd& x,
                                    const Eigen::VectorXd& y) {
  Eigen::VectorXd c = model::coriolis(model, data, q, x + y);
  c -= model::coriolis(model, data, q, x);
  c -= model::coriolis(model, data, q, y);
  return 0.5 * c;
}

Eigen::MatrixXd mass_matrix_of(const model::Model& model, model::Data& data,
                               const Eigen::VectorXd& q, const Eigen::VectorXd& p) {
  const auto n = q.size();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd k = model::regressor(model, data, q, zero, zero) * p;
  Eigen::MatrixXd m(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    m.col(j) = model::regressor(model, data, q, zero, Eigen::VectorXd::Unit(n, j)) * p - k;
  }
  return 0.5 * (m + m.transpose());
}

GuardedInertia guard_inertia(const Eigen::MatrixXd& m_hat, double floor) {
  GuardedInertia g;
  const auto n = m_hat.rows();
  if (!m_hat.allFinite()) {
    g.m = floor * Eigen::MatrixXd::Identity(n, n);
    g.inverse = Eigen::MatrixXd::Identity(n, n) / floor;
    g.changed = true;
    g.smallest_eigenvalue = std::numeric_limits<double>::quiet_NaN();
    return g;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (m_hat + m_hat.transpose()));
  Eigen::VectorXd lambda = eig.eigenvalues();
  g.smallest_eigenvalue = lambda.minCoeff();
  g.changed = g.smallest_eigenvalue < floor;
  lambda = lambda.cwiseMax(floor);
  const Eigen::MatrixXd& u = eig.eigenvectors();
  g.m = u * lambda.asDiagonal() * u.transpose();
  g.inverse = u * lambda.cwiseInverse().asDiagonal() * u.transpose();
  return g;
}

namespace {
constexpr std::array<const char*, model::kParametersPerBody> kSuffix = {
    "m", "m_cx", "m_cy", "m_cz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};
constexpr std::array<const char*, model::kParametersPerBody> kUnit = {
    "kg", "kg m", "kg m", "kg m", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2"};
}  // namespace

Eigen::VectorXd parameter_scale(const model::Model& model) {
  const Eigen::VectorXd p0 = model::parameters(model);
  const auto kind = [](Eigen::Index i) {
    const Eigen::Index k = i % model::kParametersPerBody;
    return k == 0 ? 0 : (k < 4 ? 1 : 2);
  };
  std::array<double, 3> sum{0.0, 0.0, 0.0};
  std::array<int, 3> count{0, 0, 0};
  for (Eigen::Index i = 0; i < p0.size(); ++i) {
    sum[static_cast<std::size_t>(kind(i))] += std::abs(p0[i]);
    ++count[static_cast<std::size_t>(kind(i))];
  }
  Eigen::VectorXd out(p0.size());
  for (Eigen::Index i = 0; i < p0.size(); ++i) {
    const auto c = static_cast<std::size_t>(kind(i));
    out[i] = std::abs(p0[i]) + sum[c] / std::max(1, count[c]);
  }
  return out;
}

std::vector<std::string> inertial_parameter_names(const model::Model& model) {
  std::vector<std::string> out;
  for (const model::Body& b : model.bodies) {
    for (const char* s : kSuffix) out.push_back(b.name + "." + s);
  }
  return out;
}

std::vector<std::string> inertial_parameter_units(const model::Model& model) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    for (const char* u : kUnit) out.emplace_back(u);
  }
  return out;
}

std::vector<bool> gravity_parameter_mask(const model::Model& model) {
  std::vector<bool> out;
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    for (int k = 0; k < model::kParametersPerBody; ++k) out.push_back(k < 4);
  }
  return out;
}

double reference_model_p(const Eigen::VectorXd& k1, const Eigen::VectorXd& k2,
                         const Eigen::VectorXd& e1, const Eigen::VectorXd& e2) {
  return (k1.cwiseProduct(e1.cwiseAbs2()) + k2.cwiseProduct(e1.cwiseProduct(e2)) + e2.cwiseAbs2())
      .sum();
}

double reference_model_q(const Eigen::VectorXd& k1, const Eigen::VectorXd& k2,
                         const Eigen::VectorXd& e1, const Eigen::VectorXd& e2) {
  return (0.5 * k1.cwiseProduct(k2).cwiseProduct(e1.cwiseAbs2()) +
          0.5 * k2.cwiseAbs2().cwiseProduct(e1.cwiseProduct(e2)) +
          0.5 * k2.cwiseProduct(e2.cwiseAbs2()))
      .sum();
}

std::optional<std::string> reference_model_refusal(const std::string& law,
                                                   const Eigen::VectorXd& k1,
                                                   const Eigen::VectorXd& k2) {
  for (Eigen::Index j = 0; j < k1.size(); ++j) {
    if (4.0 * k1[j] <= k2[j] * k2[j]) {
      return fmt::format(
          "law '{}': parameter 'k1'[{}] = {} needs 4 k1 > k2^2 = {} (P_m of the reference "
          "model positive definite)",
          law, j, k1[j], k2[j] * k2[j]);
    }
  }
  return std::nullopt;
}

std::optional<ParameterEstimate> InertialAdaptiveLaw::parameter_estimate() const {
  if (!estimating_) return std::nullopt;
  ParameterEstimate out;
  out.names = inertial_parameter_names(context().model);
  out.units = inertial_parameter_units(context().model);
  out.estimate = p_hat_;
  out.adapted = adapted_mask();
  out.interventions = interventions_;
  if (context().robot_model) {
    out.truth = parameter_truth(*context().robot_model);
    if (out.truth) {
      Eigen::VectorXd d = p_hat_ - *out.truth;
      for (Eigen::Index i = 0; i < d.size(); ++i) {
        if (!out.adapted[static_cast<std::size_t>(i)]) d[i] = 0.0;
      }
      out.error_norm = d.norm();
    }
  }
  return out;
}

std::optional<Eigen::VectorXd> InertialAdaptiveLaw::parameter_truth(
    const model::Model& robot) const {
  if (robot.dof() != context().model.dof() ||
      robot.bodies.size() != context().model.bodies.size()) {
    return std::nullopt;
  }
  return model::parameters(robot);
}

void InertialAdaptiveLaw::reset_estimate() {
  p_hat_ = model::parameters(context().model);
  p_hat_used_ = p_hat_;
  interventions_ = 0;
  estimating_ = true;
}

void InertialAdaptiveLaw::set_adaptation_rate(double gamma) {
  estimating_ = false;  // a (re)configured law has no estimate until activate()
  gamma_ = gamma;
  gamma_diag_ = gamma * parameter_scale(context().model).cwiseAbs2();
}

double InertialAdaptiveLaw::parameter_energy(const Eigen::VectorXd& p_err) const {
  if (gamma_ <= 0.0) return 0.0;
  return 0.5 * p_err.cwiseAbs2().cwiseQuotient(gamma_diag_).sum();
}

std::vector<bool> InertialAdaptiveLaw::adapted_mask() const {
  return std::vector<bool>(static_cast<std::size_t>(p_hat_.size()), true);
}

std::optional<Eigen::VectorXd> InertialAdaptiveLaw::estimate_error(
    const Eigen::VectorXd& p_hat) const {
  if (!context().robot_model) return std::nullopt;
  const auto truth = parameter_truth(*context().robot_model);
  if (!truth) return std::nullopt;
  Eigen::VectorXd d = p_hat - *truth;
  const std::vector<bool> mask = adapted_mask();
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    if (!mask[static_cast<std::size_t>(i)]) d[i] = 0.0;
  }
  return d;
}

std::vector<ParameterSpec> ComputedTorqueAdaptiveLaw::gain_specs(const std::string& system) {
  return {{"k1", "1/s^2", ParameterShape::kPerJoint, 0.0, 1e8, true, 100.0,
           "K1 of the " + system + " (w_n^2); needs 4 K1 > K2^2"},
          {"k2", "1/s", ParameterShape::kPerJoint, 0.0, 1e4, true, 12.0,
           "K2 of the " + system + " (2 zeta w_n)"},
          {"gamma", "s^2", ParameterShape::kScalar, 0.0, 1e6, false, 0.01,
           "relative adaptation rate: Gamma = gamma diag(scale^2), scale_i = |p0_i| + mean |p0| "
           "of its kind (0: none)"},
          {"inertia_floor", "kg m^2", ParameterShape::kScalar, 0.0, 1e3, true, 1e-4,
           "the guard: smallest eigenvalue allowed in M-hat"}};
}

ConfigureResult ComputedTorqueAdaptiveLaw::configure_gains() {
  const Eigen::VectorXd k1 = parameters().vector("k1");
  const Eigen::VectorXd k2 = parameters().vector("k2");
  if (auto why = reference_model_refusal(name(), k1, k2)) return {false, *why};
  k1_ = k1;
  k2_ = k2;
  set_adaptation_rate(parameters().scalar("gamma"));
  floor_ = parameters().scalar("inertia_floor");
  return {};
}

}  // namespace arm::controller::detail
