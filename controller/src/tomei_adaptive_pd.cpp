// Adaptive PD with gravity estimation that does reach the goal, after P. Tomei, "Adaptive PD
// controller for robot manipulators", IEEE Trans. Robotics and Automation 7(4), 1991 - the fix
// of Koditschek (1987)'s eq. 34 (sec. 5.3.2): the adaptive law is driven by q' plus a bounded
// function of the position error, which makes the Lyapunov function strict in e.
//
//   e = q - q_d (set point),   phi(e) = e / (1 + |e|)       (|phi| < 1, |D phi| <= 1)
//   tau    = Y_g(q) p-hat - K_P e - K_D q'
//   p-hat' = -Gamma Y_g(q)^T (q' + epsilon phi(e)),   Gamma = gamma diag(scale^2)
//   (adaptive_support.hpp)
// with Y_g(q) = Y(q, 0, 0) the gravity regressor (masses and first moments, 4 per body, move; the
// other entries of p-hat stay). Tomei's paper uses a cross term of the same kind with a rational
// weight; the saturated phi(e) = e/(1 + |e|) used here (also Kelly's) is derived below.
// Signs: p~ = p - p-hat; closed loop M q'' + C q' + K_D q' + K_P e + Y_g p~ = 0.
//
// Lyapunov function:
//   V = 1/2 q'^T M q' + 1/2 e^T K_P e + epsilon q'^T M phi(e) + 1/2 p~^T Gamma^-1 p~    [J]
//   V' = -q'^T K_D q' + epsilon [q'^T M D phi q' + q'^T C(q, q') phi - phi^T K_P e
//                                 - phi^T K_D q']
// (skew symmetry M' = C + C^T; the adaptive law cancels both p~ terms). Since phi^T K_P e =
// e^T K_P e / (1 + |e|) and |phi| < 1 bounds the C term by c_C |q'|^2, V' is negative definite in
// (q', e) for epsilon small against K_D / (mu_M + c_C + |K_D|) and V positive definite for
// epsilon mu_M < sqrt(nu_M lambda_min(K_P)); LaSalle: the largest invariant set in V' = 0 has
// q' = 0, e = 0, so q -> q_d from every start (the estimate converges to a p-hat with
// k-hat(q_d) = k(q_d), not necessarily p). The law evaluates V and V' with context().robot_model
// and is certified when that model is given, the reference is a set point and V' <= 0 and
// V >= 0 hold at the state (the gain condition above checked where the arm is).
#include <fmt/format.h>

#include "adaptive_support.hpp"
#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class TomeiAdaptivePd final : public InertialAdaptiveLaw {
 public:
  std::string name() const override { return "tomei_adaptive_pd"; }
  std::string description() const override {
    return "adaptive PD with gravity estimation (Tomei 1991): reaches the set point";
  }
  std::string equation() const override {
    return "Tomei 1991 (fix of Koditschek (1987), eq. 34): "
           "p-hat' = -Gamma Y_g^T (q' + epsilon e/(1+|e|))";
  }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "N m/rad", ParameterShape::kMatrix, 0.0, 1e6, true, 10.0,
             "K_P, symmetric positive definite stiffness"},
            {"kd", "N m s/rad", ParameterShape::kMatrix, 0.0, 1e5, true, 2.0,
             "K_D, symmetric positive definite damping"},
            {"gamma", "1/J", ParameterShape::kScalar, 0.0, 1e6, false, 2.0,
             "relative adaptation rate of the masses and first moments: Gamma = gamma "
             "diag(scale^2) (0: none)"},
            {"epsilon", "1/s", ParameterShape::kScalar, 0.0, 1e3, true, 2.0,
             "weight of the position error phi(e) in the adaptive law and the cross term of V"}};
  }

 protected:
  std::vector<bool> adapted_mask() const override {
    return gravity_parameter_mask(context().model);
  }
  ConfigureResult on_configure() override {
    kp_ = parameters().matrix("kp");
    kd_ = parameters().matrix("kd");
    set_adaptation_rate(parameters().scalar("gamma"));
    epsilon_ = parameters().scalar("epsilon");
    return {};
  }
  void on_activate(const JointState& /*s*/, const Reference& /*r*/) override { reset_estimate(); }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    const Eigen::VectorXd e = s.q - r.q;
    const Eigen::VectorXd phi = e / (1.0 + e.norm());
    const Eigen::MatrixXd yg = gravity_regressor(context().model, data(), s.q);
    // The estimate first, then the command with it (semi-implicit order, see mrac_1dof.cpp).
    p_hat_ -= context().dt * gamma_diag_.cwiseProduct(yg.transpose() * (s.qd + epsilon_ * phi));
    p_hat_used_ = p_hat_;
    return yg * p_hat_ - kp_ * e - kd_ * s.qd;
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const Eigen::VectorXd e = s.q - r.q;
    const double ne = e.norm();
    const Eigen::VectorXd phi = e / (1.0 + ne);
    // D phi q' = q'/(1+|e|) - e (e^T q') / (|e| (1+|e|)^2)
    Eigen::VectorXd dphi_qd = s.qd / (1.0 + ne);
    if (ne > 0.0) dphi_qd -= e * (e.dot(s.qd) / (ne * (1.0 + ne) * (1.0 + ne)));
    const model::Model& m = context().robot_model ? *context().robot_model : context().model;
    model::Data& d = context().robot_model ? robot_data() : data();
    const Eigen::MatrixXd mass = model::mass_matrix(m, d, s.q);
    const Eigen::VectorXd c_phi = christoffel_product(m, d, s.q, s.qd, phi);
    LyapunovReport out;
    out.equation =
        "Tomei 1991: V = 1/2 q'^T M q' + 1/2 e^T K_P e + epsilon q'^T M phi + 1/2 p~^T Gamma^-1 p~";
    out.value =
        0.5 * s.qd.dot(mass * s.qd) + 0.5 * e.dot(kp_ * e) + epsilon_ * s.qd.dot(mass * phi);
    out.derivative =
        -s.qd.dot(kd_ * s.qd) + epsilon_ * (s.qd.dot(mass * dphi_qd) + s.qd.dot(c_phi) -
                                            phi.dot(kp_ * e) - phi.dot(kd_ * s.qd));
    out.error_norm = ne;
    const auto p_err = estimate_error(p_hat_used_);
    if (p_err && gamma_ > 0.0) out.value += parameter_energy(*p_err);
    if (!p_err) {
      out.reason = "no robot model: the parameter error p-hat - p, part of V, is unknown";
    } else if (gamma_ <= 0.0 && p_err->norm() > 0.0) {
      out.reason = "gamma = 0 with a gravity parameter error: no adaptation, no certificate";
    } else if (!is_set_point(r)) {
      out.reason = "the reference moves: the law is certified for set points only";
    } else if (*out.derivative > 0.0 || out.value < 0.0) {
      out.reason = fmt::format(
          "epsilon = {} too large for these gains here: V = {:.4g}, V' = {:.4g} (the proof needs "
          "V >= 0 and V' <= 0)",
          epsilon_, out.value, *out.derivative);
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  Eigen::MatrixXd kp_, kd_;
  double epsilon_ = 2.0;
};

}  // namespace

std::unique_ptr<ControlLaw> make_tomei_adaptive_pd() { return std::make_unique<TomeiAdaptivePd>(); }

}  // namespace arm::controller::detail
