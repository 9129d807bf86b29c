// Model-reference adaptive control of the 1-DOF arm M theta'' = u, Koditschek (1987), sec. 2.3.4.
//
// Reference model (the pole-placement loop of sec. 2.2.3), integrated inside the law:
//   x_m' = A_m x_m + b_m u_pc,   A_m = [0 1; -k1 -k2],   b_m = [0; 1]
// driven by the inverse-filter precompensator u_pc = theta_d'' + k2 theta_d' + k1 theta_d (sec.
// 2.3.3), so that the model reproduces the reference exactly from x_m(0) = (theta_d, theta_d')(0);
// x_m is set there by activate() and stepped each compute() by the plant's own scheme
// (semi-implicit Euler: x_m2 += dt x_m2', then x_m1 += dt x_m2), so e = x_m - x is the tracking
// error of the reference.
// Law and gain estimates, w = [theta, theta', u_pc]^T:
//   u = k-hat^T w,   k-hat = [alpha-hat, beta-hat, gamma-hat]     [N m]
// The true gains, for which A + b [alpha beta] = A_m and gamma b = b_m, are alpha = -M k1,
// beta = -M k2, gamma = M; the initial estimate takes them with the controller's M-hat.
// Adaptive law:  k-hat' = Gamma w (e^T P_m b_m) = Gamma w (k2/2 e1 + e2),   e = x_m - x.
// Where the code differs from the print: the scan's u_ad = alpha-hat theta + beta-hat u_pc drops
// the velocity feedback beta-hat theta' (and labels gamma-hat's term beta-hat); and with
// k~ = k - k-hat the error system is e' = A_m e + (1/gamma) b_m k~^T w (the print has a minus),
// so the adaptive law carries a plus: k-hat' = +Gamma w e^T P_m b_m, i.e. its printed
// [(theta - theta_m) k2/2 + (theta' - theta_m')] enters with a minus sign.
//
// Adaptation rate Gamma = gamma M-hat I (M-hat the controller's inertia, so gamma is relative:
// the same for a 2e-4 kg m^2 pendulum and a heavy arm).
// Lyapunov function (Koditschek (1987)'s extended candidate, with the adaptation rate Gamma):
//   V = 1/2 e^T P_m e + 1/(2 M) k~^T Gamma^-1 k~,   P_m = [k1 k2/2; k2/2 1]   [rad^2/s^2]
//   V' = 1/2 e^T (P_m A_m + A_m^T P_m) e = -e^T Q e,  Q = [k1 k2/2, k2^2/4; k2^2/4, k2/2]
// P_m and Q are positive definite iff 4 k1 > k2^2 (configure refuses otherwise). V needs the true
// M (context().robot_model); certified when it is given. e -> 0 follows from V' = -e^T Q e and
// bounded signals (Barbalat); k-hat converges to k only with a persistently exciting reference.
// Default gains: the gain error's share of V grows with k1^2 (alpha = -M k1), and the error e that
// drives the adaptation shrinks with k1, so a soft reference model (k1 = 4, k2 = 3: w_n = 2 rad/s,
// zeta = 0.75) adapts fastest for a given rate; gamma = 50 is the largest rate whose sampled loop
// kept V within 1 % of non-increasing in the MRAC test (M-hat = M/5 and 5 M).
#include <fmt/format.h>

#include "adaptive_support.hpp"
#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class Mrac1Dof final : public ControlLaw {
 public:
  std::string name() const override { return "mrac_1dof"; }
  std::string description() const override {
    return "model-reference adaptive control of the 1-DOF arm (gain estimates, model state)";
  }
  std::string equation() const override { return "sec. 2.3.4 (model reference adaptive)"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"k1", "1/s^2", ParameterShape::kScalar, 0.0, 1e8, true, 4.0,
             "reference model stiffness (w_n^2); needs 4 k1 > k2^2"},
            {"k2", "1/s", ParameterShape::kScalar, 0.0, 1e4, true, 3.0,
             "reference model damping (2 zeta w_n)"},
            {"gamma", "s^2/rad^2", ParameterShape::kScalar, 0.0, 1e6, false, 50.0,
             "relative adaptation rate: Gamma = gamma M-hat I, M-hat the initial inertia estimate "
             "(0: none)"}};
  }
  bool has_memory() const override { return true; }
  std::optional<ParameterEstimate> parameter_estimate() const override {
    if (!active()) return std::nullopt;
    ParameterEstimate out;
    out.names = {"alpha", "beta", "gamma"};
    out.units = {"N m/rad", "N m s/rad", "kg m^2"};
    out.estimate = k_hat_;
    out.adapted = {true, true, true};
    if (context().robot_model) {
      out.truth = parameter_truth(*context().robot_model);
      if (out.truth) out.error_norm = (k_hat_ - *out.truth).norm();
    }
    return out;
  }
  std::optional<Eigen::VectorXd> parameter_truth(const model::Model& robot) const override {
    if (robot.dof() != 1) return std::nullopt;
    model::Data d(robot);
    return gains_for(model::mass_matrix(robot, d, Eigen::VectorXd::Zero(1))(0, 0));
  }

 protected:
  ConfigureResult on_configure() override {
    if (context().model.dof() != 1) {
      return {false, fmt::format("law 'mrac_1dof' needs a 1-DOF arm; robot '{}' has {} joints",
                                 context().model.name, context().model.dof())};
    }
    if (auto why = not_lti_reason(context().model, data())) {
      return {false, fmt::format("law 'mrac_1dof' needs the LTI arm M theta'' = u of sec. 2.1 "
                                 "(constant M, no gravity): {}",
                                 *why)};
    }
    // Refuse before changing any member: a refusal leaves the law as it was.
    const double k1 = parameters().scalar("k1");
    const double k2 = parameters().scalar("k2");
    if (auto why = reference_model_refusal(name(), Eigen::VectorXd::Constant(1, k1),
                                           Eigen::VectorXd::Constant(1, k2))) {
      return {false, *why};
    }
    k1_ = k1;
    k2_ = k2;
    gamma_ = parameters().scalar("gamma");
    m_hat_ = model::mass_matrix(context().model, data(), Eigen::VectorXd::Zero(1))(0, 0);
    on_robot_model();
    return {};
  }
  void on_robot_model() override {
    if (context().robot_model) {
      model::Data d(*context().robot_model);
      m_true_ = model::mass_matrix(*context().robot_model, d, Eigen::VectorXd::Zero(1))(0, 0);
    }
  }
  void on_activate(const JointState& /*s*/, const Reference& r) override {
    xm_ = Eigen::Vector2d(r.q[0], reference_velocity(r, 1)[0]);
    xm_used_ = xm_;
    k_hat_ = gains_for(m_hat_);
    k_hat_used_ = k_hat_;
  }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    const double u_pc =
        reference_acceleration(r, 1)[0] + k2_ * reference_velocity(r, 1)[0] + k1_ * r.q[0];
    const Eigen::Vector3d w(s.q[0], s.qd[0], u_pc);
    const Eigen::Vector2d e = xm_ - Eigen::Vector2d(s.q[0], s.qd[0]);
    // The estimate first, then the command with it (the semi-implicit order, as the plant
    // steps velocity before position: explicit order would add energy to the lossless exchange
    // between e and k~ at every step).
    const double dt = context().dt;
    k_hat_ += dt * gamma_ * m_hat_ * w * (0.5 * k2_ * e[0] + e[1]);
    k_hat_used_ = k_hat_;
    xm_used_ = xm_;
    const double u = k_hat_.dot(w);
    xm_[1] += dt * (-k1_ * xm_[0] - k2_ * xm_[1] + u_pc);
    xm_[0] += dt * xm_[1];
    return Eigen::VectorXd::Constant(1, u);
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& /*r*/) override {
    const Eigen::VectorXd e1 = Eigen::VectorXd::Constant(1, xm_used_[0] - s.q[0]);
    const Eigen::VectorXd e2 = Eigen::VectorXd::Constant(1, xm_used_[1] - s.qd[0]);
    const Eigen::VectorXd k1 = Eigen::VectorXd::Constant(1, k1_);
    const Eigen::VectorXd k2 = Eigen::VectorXd::Constant(1, k2_);
    LyapunovReport out;
    out.unit = "rad^2/s^2";
    out.equation = "sec. 2.3.4: V = 1/2 e^T P_m e + 1/(2 M) k~^T Gamma^-1 k~";
    out.value = 0.5 * reference_model_p(k1, k2, e1, e2);
    out.derivative = -reference_model_q(k1, k2, e1, e2);
    out.error_norm = std::hypot(e1[0], e2[0]);
    if (!context().robot_model) {
      out.reason = "no robot model: the gain error k - k-hat, part of V, is unknown";
      return out;
    }
    const Eigen::Vector3d k_err = gains_for(m_true_) - k_hat_used_;
    if (gamma_ > 0.0) {
      out.value += 0.5 * k_err.squaredNorm() / (m_true_ * gamma_ * m_hat_);
      out.certified = true;
    } else if (k_err.norm() > 1e-12 * gains_for(m_true_).norm()) {
      out.reason = "gamma = 0 with a gain error: no adaptation, no certificate";
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  [[nodiscard]] Eigen::Vector3d gains_for(double m) const { return {-m * k1_, -m * k2_, m}; }

  double k1_ = 4.0, k2_ = 3.0, gamma_ = 50.0, m_hat_ = 1.0, m_true_ = 1.0;
  Eigen::Vector2d xm_ = Eigen::Vector2d::Zero(), xm_used_ = Eigen::Vector2d::Zero();
  Eigen::Vector3d k_hat_ = Eigen::Vector3d::Zero(), k_hat_used_ = Eigen::Vector3d::Zero();
};

}  // namespace

std::unique_ptr<ControlLaw> make_mrac_1dof() { return std::make_unique<Mrac1Dof>(); }

}  // namespace arm::controller::detail
