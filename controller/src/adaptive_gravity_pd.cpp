// Adaptive gravity cancellation for a PD controller, Koditschek (1987), sec. 5.3.2, eq. (34) -
// Koditschek (1987)'s example of an adaptive law that does NOT reach the goal.
//
//   tau    = Y_g(q) p-hat - K2 q' - K1 (q - q_d)          (k-hat(q) = Y_g(q) p-hat)
//   p-hat' = -Gamma Y_g(q)^T q',   Gamma = gamma diag(scale^2) (adaptive_support.hpp)
// with Y_g(q) = Y(q, 0, 0) the gravity regressor (k(q) = Y_g p; only the masses and first moments,
// 4 per body, enter it; the other entries of p-hat never move).
// Where the code differs from the print: Koditschek (1987) writes u = H p-hat - K2 x2 - K1 x1 with
// x1 = q_d - q, which with the correct dynamics (eq. 16) is positive position feedback; its own
// closed loop (34), x2' = -M^-1 [(B + K2) x2 + K1 x1 + H p~], holds with x1 = q - q_d, which is
// what the code uses. Signs: e = q - q_d, p~ = p - p-hat (Koditschek (1987)'s), so
//   M q'' + (B + K2) q' + K1 e + Y_g p~ = 0,   p~' = Gamma Y_g^T q'.                     (34)
//
// Lyapunov function (Koditschek (1987)'s "total energy" extended by the parameter error):
//   V = 1/2 q'^T M q' + 1/2 e^T K1 e + 1/2 p~^T Gamma^-1 p~,     V' = -q'^T K2 q' <= 0.
// V is non-increasing, so solutions are bounded and (LaSalle) q' -> 0, but the equilibria are
// the whole manifold  K1 (q - q_d) = Y_g(q) (p-hat - p) = k-hat(q) - k(q)  (Koditschek (1987)'s M):
// the arm stops wherever the PD spring balances the gravity error. Integrating the adaptive law,
// p-hat(t) = p-hat(0) - Gamma [u(q(t)) - u(q(0))] with U(q) = u(q)^T p the potential energy, so
// the limit point is a critical point of
//   W(q) = 1/2 e^T K1 e + U(q) - u(q)^T p-hat(0) + 1/2 |u(q) - u(q(0))|^2_Gamma
// and the estimate there is fixed by q alone (checked in adaptive_gravity_manifold_test). The
// law therefore never reports a certificate of convergence to the goal; its report gives V,
// V' and how far the arm is from q_d.
#include <fmt/format.h>

#include "adaptive_support.hpp"
#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class AdaptiveGravityPd final : public InertialAdaptiveLaw {
 public:
  std::string name() const override { return "adaptive_gravity_pd"; }
  std::string description() const override {
    return "PD with adaptive gravity cancellation (stops on a manifold of equilibria, not the "
           "goal)";
  }
  std::string equation() const override { return "eq. 34 (sec. 5.3.2)"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "N m/rad", ParameterShape::kMatrix, 0.0, 1e6, true, 10.0,
             "K1, symmetric positive definite stiffness"},
            {"kd", "N m s/rad", ParameterShape::kMatrix, 0.0, 1e5, true, 2.0,
             "K2, symmetric positive definite damping"},
            {"gamma", "1/J", ParameterShape::kScalar, 0.0, 1e6, false, 0.1,
             "relative adaptation rate of the masses and first moments: Gamma = gamma "
             "diag(scale^2) (0: none)"}};
  }

 protected:
  std::vector<bool> adapted_mask() const override {
    return gravity_parameter_mask(context().model);
  }
  ConfigureResult on_configure() override {
    k1_ = parameters().matrix("kp");
    k2_ = parameters().matrix("kd");
    set_adaptation_rate(parameters().scalar("gamma"));
    return {};
  }
  void on_activate(const JointState& /*s*/, const Reference& /*r*/) override { reset_estimate(); }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    const Eigen::MatrixXd yg = gravity_regressor(context().model, data(), s.q);
    // The estimate first, then the command with it (semi-implicit order, see mrac_1dof.cpp).
    p_hat_ -= context().dt * gamma_diag_.cwiseProduct(yg.transpose() * s.qd);
    p_hat_used_ = p_hat_;
    return yg * p_hat_ - k2_ * s.qd - k1_ * (s.q - r.q);
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const Eigen::VectorXd e = s.q - r.q;
    LyapunovReport out;
    out.equation = "eq. 34: V = 1/2 q'^T M q' + 1/2 e^T K1 e + 1/2 p~^T Gamma^-1 p~";
    out.derivative = -s.qd.dot(k2_ * s.qd);
    out.error_norm = e.norm();
    const model::Model& m = context().robot_model ? *context().robot_model : context().model;
    model::Data& d = context().robot_model ? robot_data() : data();
    out.value = 0.5 * s.qd.dot(model::mass_matrix(m, d, s.q) * s.qd) + 0.5 * e.dot(k1_ * e);
    const auto p_err = estimate_error(p_hat_used_);
    if (p_err && gamma_ > 0.0) out.value += parameter_energy(*p_err);
    // The equilibrium residual: how far the PD spring is from balancing the gravity error.
    out.reason = fmt::format(
        "no certificate of convergence to the goal: V' = -q'^T K2 q' <= 0 only bounds the motion, "
        "whose limit is a point of the manifold K1 (q - q_d) = k-hat(q) - k(q) (Koditschek (1987), "
        "sec. 5.3.2); "
        "|q - q_d| = {:.4g} rad now",
        e.norm());
    if (!is_set_point(r)) out.reason += "; the reference moves (eq. 34 is a set-point law)";
    return out;
  }

 private:
  Eigen::MatrixXd k1_, k2_;
};

}  // namespace

std::unique_ptr<ControlLaw> make_adaptive_gravity_pd() {
  return std::make_unique<AdaptiveGravityPd>();
}

}  // namespace arm::controller::detail
