// Helpers shared by the adaptive laws (internal to arm_controller): regressors built on
// model::regressor, M-hat from any parameter vector, the guard against an M-hat that is not
// positive definite, and a base class that holds an inertial-parameter estimate p-hat.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/control_law.hpp"

namespace arm::controller::detail {

/// The adaptive laws' factories (one file each), for the registry.
std::unique_ptr<ControlLaw> make_mrac_1dof();
std::unique_ptr<ControlLaw> make_adaptive_gravity_pd();
std::unique_ptr<ControlLaw> make_adaptive_computed_torque();
std::unique_ptr<ControlLaw> make_craig_hsu_sastry();
std::unique_ptr<ControlLaw> make_slotine_li();
std::unique_ptr<ControlLaw> make_tomei_adaptive_pd();

/// k(q) = Y_g(q) p: the gravity regressor Y(q, 0, 0) [N m per parameter unit].
Eigen::MatrixXd gravity_regressor(const model::Model& model, model::Data& data,
                                  const Eigen::VectorXd& q);

/// The Slotine-Li regressor: Y_sl(q, q', v, a) p = M(q) a + C(q, q') v + k(q), with C the
/// Christoffel-symbol matrix (M' - 2C skew). Built from model::regressor by polarisation:
/// C(q, x) y is symmetric bilinear in (x, y) and C(q, x) x = B(q, x) x = Y(q, x, 0) p - k(q), so
///   C(q, q') v = 1/2 [Y(q, q'+v, 0) - Y(q, q', 0) - Y(q, v, 0) + Y(q, 0, 0)] p.
Eigen::MatrixXd slotine_li_regressor(const model::Model& model, model::Data& data,
                                     const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                     const Eigen::VectorXd& v, const Eigen::VectorXd& a);

/// C(q, x) y for the model's own parameters (Christoffel C, by the same polarisation).
Eigen::VectorXd christoffel_product(const model::Model& model, model::Data& data,
                                    const Eigen::VectorXd& q, const Eigen::VectorXd& x,
                                    const Eigen::VectorXd& y);

/// M(q) for any parameter vector p (also one that is not physical): column j is
/// Y(q, 0, e_j) p - Y(q, 0, 0) p. Symmetrised.
Eigen::MatrixXd mass_matrix_of(const model::Model& model, model::Data& data,
                               const Eigen::VectorXd& q, const Eigen::VectorXd& p);

/// The guard against an estimate whose inertia matrix is not positive definite: the symmetric
/// eigen decomposition of M-hat with every eigenvalue below `floor` raised to `floor` (the
/// nearest matrix, in the Frobenius norm, whose eigenvalues are all >= floor). A non-finite
/// M-hat is replaced by floor * I. `changed` says whether the guard acted.
struct GuardedInertia {
  Eigen::MatrixXd m;        ///< the matrix the law uses [kg m^2]
  Eigen::MatrixXd inverse;  ///< its inverse
  bool changed = false;
  double smallest_eigenvalue = 0.0;  ///< of the unguarded M-hat
};
GuardedInertia guard_inertia(const Eigen::MatrixXd& m_hat, double floor);

/// A scale for each inertial parameter: |p0_i| + the mean |p0| over the entries of the same
/// kind (mass; first moment; inertia) of all bodies, p0 = parameters(model). The adaptation rates
/// are Gamma = gamma diag(scale^2), so that gamma is a relative rate, the same for a 5 kg link
/// and a 0.01 kg m^2 inertia; the projection box of craig_hsu_sastry is p0 +- r scale.
Eigen::VectorXd parameter_scale(const model::Model& model);

/// "body.m", "body.m_cx", ... "body.Izz" for every body, and their units.
std::vector<std::string> inertial_parameter_names(const model::Model& model);
std::vector<std::string> inertial_parameter_units(const model::Model& model);

/// Indices (into p) of the parameters gravity depends on: m, m cx, m cy, m cz of each body.
std::vector<bool> gravity_parameter_mask(const model::Model& model);

/// P = [K1, K2/2; K2/2, I] and Q = -(P A + A^T P)/2 = [K1 K2/2, K2^2/4; K2^2/4, K2/2] of the
/// reference model x' = [0 I; -K1 -K2] x + [0; I] u (Koditschek (1987), secs. 2.3.4, 5.3.1), joint
/// by joint with diagonal K1, K2: e^T P e and e^T Q e for e = (e1, e2) stacked per joint.
double reference_model_p(const Eigen::VectorXd& k1, const Eigen::VectorXd& k2,
                         const Eigen::VectorXd& e1, const Eigen::VectorXd& e2);
double reference_model_q(const Eigen::VectorXd& k1, const Eigen::VectorXd& k2,
                         const Eigen::VectorXd& e1, const Eigen::VectorXd& e2);
/// Refusal unless 4 k1_j > k2_j^2 for every joint (P and Q positive definite), naming `k1`.
std::optional<std::string> reference_model_refusal(const std::string& law,
                                                   const Eigen::VectorXd& k1,
                                                   const Eigen::VectorXd& k2);

/// Base of the laws that estimate the inertial parameters p (10 per body). The estimate starts
/// at the parameters of context().model (the controller's model is its initial p-hat) on every
/// activate(); the truth is context().robot_model's p.
class InertialAdaptiveLaw : public ControlLaw {
 public:
  [[nodiscard]] bool has_memory() const override { return true; }
  [[nodiscard]] std::optional<ParameterEstimate> parameter_estimate() const override;
  [[nodiscard]] std::optional<Eigen::VectorXd> parameter_truth(
      const model::Model& robot) const override;

 protected:
  /// p-hat := p of context().model; interventions := 0. Call from on_activate().
  void reset_estimate();
  /// Gamma := gamma diag(parameter_scale(context().model)^2); no estimate until the next
  /// activate(). Call from on_configure().
  void set_adaptation_rate(double gamma);
  /// 1/2 p~^T Gamma^-1 p~ (0 if gamma = 0).
  [[nodiscard]] double parameter_energy(const Eigen::VectorXd& p_err) const;
  /// Which entries the law moves (default: all).
  [[nodiscard]] virtual std::vector<bool> adapted_mask() const;
  /// p-hat - p over the adapted entries (others zero), nullopt without a robot model.
  [[nodiscard]] std::optional<Eigen::VectorXd> estimate_error(const Eigen::VectorXd& p_hat) const;

  Eigen::VectorXd p_hat_;       ///< the estimate the next command uses
  Eigen::VectorXd p_hat_used_;  ///< the estimate the last command used (V is evaluated with it)
  Eigen::VectorXd gamma_diag_;  ///< diagonal of Gamma
  double gamma_ = 0.0;          ///< the relative rate gamma
  long interventions_ = 0;
  bool estimating_ = false;
};

/// What the two adaptive computed-torque laws of 5.3.1 share: the gains K1, K2 of their error
/// (reference-model) system, the rate gamma and the guard's inertia floor, with their specs.
class ComputedTorqueAdaptiveLaw : public InertialAdaptiveLaw {
 protected:
  /// k1, k2 (described as gains of `system`), gamma, inertia_floor.
  static std::vector<ParameterSpec> gain_specs(const std::string& system);
  /// Reads and checks them (4 K1 > K2^2) before changing any member: a refusal leaves the law
  /// as it was.
  ConfigureResult configure_gains();

  Eigen::VectorXd k1_, k2_;
  double floor_ = 1e-4;  ///< [kg m^2] smallest eigenvalue allowed in M-hat
};

}  // namespace arm::controller::detail
