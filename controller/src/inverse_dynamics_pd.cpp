// Inverse-dynamics feed-forward plus PD feedback, Koditschek (1987), sec. 2.3.3 (u_serv = u_fb +
// u_pc).
//
//   tau = M-hat(q_r) q_r'' + B-hat(q_r, q_r') q_r' + k-hat(q_r)          (u_pc, on the reference)
//       + Kp (q_r - q) + Kd (q_r' - q')                                   (u_fb, PD of eq. 3)
//
// Koditschek (1987)'s 2.3.3 derives u_id = M (theta_d'' + k^T [theta_d, theta_d']) for the LTI arm
// with the pole-placement feedback (10); the printed formula has lost a bracket and the sign of the
// feedback term. Here the feed-forward is the model's inverse dynamics along the reference
// (known in advance, as 2.3.3 requires), computed off the state, and the feedback is a PD in
// torque units. Signs: e = q - q_r.
//
// Lyapunov function: for the LTI arm (constant M, no gravity) with the exact model the error
// obeys M e'' + Kd e' + Kp e = 0, and
//   V = 1/2 e'^T M e' + 1/2 e^T Kp e,     V' = -e'^T Kd e'
// (2.3.3's V with M kept): certified. On an arm with M(q), B and k the feed-forward evaluated
// on q_r instead of q leaves M(q) - M(q_r), B and k differences in the error dynamics: only
// local, high-gain stability; V is reported without a certificate or derivative.
#include <fmt/format.h>

#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class InverseDynamicsPd final : public ControlLaw {
 public:
  std::string name() const override { return "inverse_dynamics_pd"; }
  std::string description() const override {
    return "inverse-dynamics feed-forward on the reference plus PD";
  }
  std::string equation() const override { return "sec. 2.3.3 (u_id) + eq. 3"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "N m/rad", ParameterShape::kPerJoint, 0.0, 1e6, true, 10.0,
             "PD stiffness, per joint"},
            {"kd", "N m s/rad", ParameterShape::kPerJoint, 0.0, 1e5, true, 1.0,
             "PD damping, per joint"}};
  }

 protected:
  ConfigureResult on_configure() override {
    kp_ = parameters().vector("kp");
    kd_ = parameters().vector("kd");
    not_lti_ = not_lti_reason(context().model, data());
    mismatch_ = dynamics_differ_over_range(context());
    return {};
  }
  void on_robot_model() override { mismatch_ = dynamics_differ_over_range(context()); }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const Eigen::VectorXd qd_r = reference_velocity(r, n);
    Eigen::VectorXd tau =
        model::inverse_dynamics(context().model, data(), r.q, qd_r, reference_acceleration(r, n));
    tau += kp_.cwiseProduct(r.q - s.q) + kd_.cwiseProduct(qd_r - s.qd);
    return tau;
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const Eigen::VectorXd e = s.q - r.q;
    const Eigen::VectorXd ed = s.qd - reference_velocity(r, n);
    LyapunovReport out;
    out.equation = "sec. 2.3.3: V = 1/2 e'^T M e' + 1/2 e^T Kp e, " + inertia_used(context());
    model::Data& d = context().robot_model ? robot_data() : data();
    out.value = 0.5 * ed.dot(model::mass_matrix(arm_model(context()), d, s.q) * ed) +
                0.5 * e.dot(kp_.cwiseProduct(e));
    if (not_lti_) {
      out.reason =
          "no global certificate: the feed-forward is evaluated on the reference, and "
          "on this arm the error dynamics keep M(q) - M(q_r), B and k differences (" +
          *not_lti_ + ")";
    } else if (mismatch_) {
      out.derivative = -ed.dot(kd_.cwiseProduct(ed));
      out.reason =
          "no certificate: the feed-forward is exact only with the robot's model; " + *mismatch_;
    } else {
      out.derivative = -ed.dot(kd_.cwiseProduct(ed));
      out.certified = true;
    }
    return out;
  }

 private:
  Eigen::VectorXd kp_, kd_;
  std::optional<std::string> not_lti_, mismatch_;
};

}  // namespace

std::unique_ptr<ControlLaw> make_inverse_dynamics_pd() {
  return std::make_unique<InverseDynamicsPd>();
}

}  // namespace arm::controller::detail
