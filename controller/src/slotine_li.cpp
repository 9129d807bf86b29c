// The Slotine-Li adaptive law (J.-J. E. Slotine and W. Li, "On the adaptive control of robot
// manipulators", Int. J. Robotics Research 6(3), 1987) - what came after Koditschek (1987)'s
// sec. 5.3: no joint acceleration and no inverse of M-hat.
//
//   e    = q - q_d,   q_r' = q_d' - Lambda e,   q_r'' = q_d'' - Lambda e',   s = q' - q_r'
//   tau  = Y_sl(q, q', q_r', q_r'') p-hat - K_D s
//   p-hat' = -Gamma Y_sl^T s,   Gamma = gamma diag(scale^2) (adaptive_support.hpp)
// with Y_sl p = M(q) q_r'' + C(q, q') q_r' + k(q) (C the Christoffel matrix, so M' - 2C is skew:
// Koditschek (1987)'s Corollary 3) and p the inertial parameters of model/parameters.hpp (10 per
// body). Sign conventions: e = q - q_d, p~ = p-hat - p. The closed loop is
//   M s' + (C + K_D) s = Y_sl p~.
//
// Lyapunov function:
//   V = 1/2 s^T M(q) s + 1/2 p~^T Gamma^-1 p~   [J]
//   V' = s^T (Y_sl p~ - C s - K_D s) + 1/2 s^T M' s + p~^T Gamma^-1 p-hat' = -s^T K_D s <= 0
// (skew symmetry cancels 1/2 s^T (M' - 2C) s; the adaptive law cancels s^T Y_sl p~). So s, p~ are
// bounded; s is square integrable and s' bounded, hence s -> 0 (Barbalat) and e -> 0, since
// e' = -Lambda e + s. The estimate need not converge to p. V needs the true M and p: the law
// evaluates it with context().robot_model and is certified only when it has one; the plant's
// discrete time (1 kHz, zero-order hold, explicit Euler adaptation) makes V' hold to O(dt).
// p-hat starts at the controller's model's parameters on every activate().
#include <fmt/format.h>

#include "adaptive_support.hpp"
#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class SlotineLi final : public InertialAdaptiveLaw {
 public:
  std::string name() const override { return "slotine_li"; }
  std::string description() const override {
    return "Slotine-Li adaptive tracking law (1987): estimates the inertial parameters";
  }
  std::string equation() const override {
    return "Slotine & Li 1987 (after Koditschek (1987), sec. 5.3): tau = Y p-hat - K_D s, p-hat' = "
           "-Gamma Y^T s";
  }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"lambda", "1/s", ParameterShape::kPerJoint, 0.0, 1e4, true, 5.0,
             "Lambda: the sliding variable s = e' + Lambda e (bandwidth of e given s)"},
            {"kd", "N m s/rad", ParameterShape::kMatrix, 0.0, 1e5, true, 2.0,
             "K_D, symmetric positive definite gain on s"},
            {"gamma", "1/J", ParameterShape::kScalar, 0.0, 1e6, false, 1.0,
             "relative adaptation rate: Gamma = gamma diag(scale^2), scale_i = |p0_i| + mean |p0| "
             "of its kind (0: none)"}};
  }

 protected:
  ConfigureResult on_configure() override {
    lambda_ = parameters().vector("lambda");
    kd_ = parameters().matrix("kd");
    set_adaptation_rate(parameters().scalar("gamma"));
    return {};
  }
  void on_activate(const JointState& /*s*/, const Reference& /*r*/) override { reset_estimate(); }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const Eigen::VectorXd qd_d = reference_velocity(r, n);
    const Eigen::VectorXd e = s.q - r.q;
    const Eigen::VectorXd ed = s.qd - qd_d;
    const Eigen::VectorXd qr_d = qd_d - lambda_.cwiseProduct(e);
    const Eigen::VectorXd qr_dd = reference_acceleration(r, n) - lambda_.cwiseProduct(ed);
    const Eigen::VectorXd sliding = s.qd - qr_d;
    const Eigen::MatrixXd y = slotine_li_regressor(context().model, data(), s.q, s.qd, qr_d, qr_dd);
    // The estimate first, then the command with it (semi-implicit order, see mrac_1dof.cpp).
    p_hat_ -= context().dt * gamma_diag_.cwiseProduct(y.transpose() * sliding);
    p_hat_used_ = p_hat_;
    return y * p_hat_ - kd_ * sliding;
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const Eigen::VectorXd e = s.q - r.q;
    const Eigen::VectorXd sliding = s.qd - reference_velocity(r, n) + lambda_.cwiseProduct(e);
    LyapunovReport out;
    out.equation = "Slotine-Li: V = 1/2 s^T M s + 1/2 p~^T Gamma^-1 p~";
    out.derivative = -sliding.dot(kd_ * sliding);
    const auto p_err = estimate_error(p_hat_used_);
    const model::Model& m = context().robot_model ? *context().robot_model : context().model;
    model::Data& d = context().robot_model ? robot_data() : data();
    out.value = 0.5 * sliding.dot(model::mass_matrix(m, d, s.q) * sliding);
    if (!p_err) {
      out.reason = "no robot model: the parameter error p-hat - p, part of V, is unknown";
    } else if (gamma_ <= 0.0) {
      if (p_err->norm() > 0.0) {
        out.reason = "gamma = 0 with a parameter error: no adaptation, no certificate";
      } else {
        out.certified = true;
      }
    } else {
      out.value += parameter_energy(*p_err);
      out.certified = true;
    }
    return out;
  }

 private:
  Eigen::VectorXd lambda_;
  Eigen::MatrixXd kd_;
};

}  // namespace

std::unique_ptr<ControlLaw> make_slotine_li() { return std::make_unique<SlotineLi>(); }

}  // namespace arm::controller::detail
