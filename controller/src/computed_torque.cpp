// Computed torque in joint space, Koditschek (1987), eq. (32) with h = I (sec. 5.2.1).
//
//   tau = M-hat(q) v + B-hat(q, q') q' + k-hat(q),
//   v   = q_r'' + Kd (q_r' - q') + Kp (q_r - q)              (eq. 31 with the inverse filter)
//
// With h = I, Dh = I and (Dh)' = 0, so eq. 32, u = B x2 + k + M Dh^-1 [v - (Dh)' x2], reduces
// to u = B x2 + k + M v as the paper itself states; v is eq. 31's -K z + Gamma_id(z_d) with the
// inverse filter Gamma_id = K z_d + z_d''. Signs: e = q - q_r; the code computes
// M v + (B q' + k) as one inverse-dynamics call, inverse_dynamics(q, q', v).
//
// Lyapunov function: with the exact model the error obeys e'' + Kd e' + Kp e = 0 (eq. 30 under
// eq. 31), so with diagonal gains
//   V = 1/2 e'^T e' + 1/2 e^T Kp e   [rad^2/s^2],    V' = -e'^T Kd e'
// (the V of sec. 2.3.3, joint by joint; LaSalle on the LTI error system gives e -> 0).
// V has no M (the loop is normalised by it), so the same V whatever the model. Certified when the
// controller's dynamics are the robot model's over the joint range (M, B and k sampled,
// law_support.hpp, at configure() and after each change of the robot model): with a payload the
// plant announced or any parameter error the linearisation is not exact and the law says it has
// no certificate.
#include <fmt/format.h>

#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class ComputedTorque final : public ControlLaw {
 public:
  std::string name() const override { return "computed_torque"; }
  std::string description() const override { return "computed torque in joint space (h = I)"; }
  std::string equation() const override { return "eq. 32 with h = I (sec. 5.2.1)"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "1/s^2", ParameterShape::kPerJoint, 0.0, 1e8, true, 100.0,
             "position gain of the linearised loop (w_n^2)"},
            {"kd", "1/s", ParameterShape::kPerJoint, 0.0, 1e4, true, 20.0,
             "velocity gain of the linearised loop (2 zeta w_n)"}};
  }

 protected:
  ConfigureResult on_configure() override {
    kp_ = parameters().vector("kp");
    kd_ = parameters().vector("kd");
    mismatch_ = dynamics_differ_over_range(context());
    return {};
  }
  void on_robot_model() override { mismatch_ = dynamics_differ_over_range(context()); }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const Eigen::VectorXd v = reference_acceleration(r, n) +
                              kd_.cwiseProduct(reference_velocity(r, n) - s.qd) +
                              kp_.cwiseProduct(r.q - s.q);
    return model::inverse_dynamics(context().model, data(), s.q, s.qd, v);
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const Eigen::VectorXd e = s.q - r.q;
    const Eigen::VectorXd ed = s.qd - reference_velocity(r, n);
    LyapunovReport out;
    out.equation = "eq. 30-32: V = 1/2 e'^T e' + 1/2 e^T Kp e (normalised by M: no M in V)";
    out.unit = "rad^2/s^2";
    out.value = 0.5 * ed.squaredNorm() + 0.5 * e.dot(kp_.cwiseProduct(e));
    out.derivative = -ed.dot(kd_.cwiseProduct(ed));
    // D_e V = Kp e; q'' = v, the commanded acceleration (the exact model's closed loop).
    const Eigen::VectorXd v =
        reference_acceleration(r, n) - kd_.cwiseProduct(ed) - kp_.cwiseProduct(e);
    out.half_step_rate = kp_.cwiseProduct(e).norm() * v.norm();
    if (mismatch_) {
      out.reason =
          "no certificate: computed torque linearises exactly only with the robot's "
          "model; " +
          *mismatch_;
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  Eigen::VectorXd kp_, kd_;
  std::optional<std::string> mismatch_;
};

}  // namespace

std::unique_ptr<ControlLaw> make_computed_torque() { return std::make_unique<ComputedTorque>(); }

}  // namespace arm::controller::detail
