// PD with gravity cancellation, Koditschek (1987), eq. (20), Theorem 3.
//
//   tau = k-hat(q) - K2 q' - K1 (q - q_d)                                      (eq. 20)
//
// Where the code differs from the print: the scan prints u = k(q) + K2 x2 + K1 (x1 - q_d),
// written against its eq. 24 which carries the sign error q2' = M^-1 [B q2 + k - tau] (the
// correct dynamics are q2' = -M^-1 [B q2 + k - tau], eq. 16). Theorem 3's own closed loop,
// x2' = -M^-1 [(B + K2) x2 + K1 (x1 - q_d)], follows from the correct dynamics only with the
// minus signs used here.
//
// Sign conventions: x1 = q, x2 = q', e = q - q_d; K1 = kp, K2 = kd symmetric positive definite
// (any, not only diagonal: Theorem 3 holds for every such pair).
//
// Lyapunov function (Theorem 3's proof, origin moved to q_d):
//   V = 1/2 e^T K1 e + 1/2 q'^T M(q) q',     V' = -q'^T K2 q' + q'^T (k-hat(q) - k(q))
// With exact gravity V' = -q'^T K2 q' <= 0 (Corollary 3) and LaSalle gives global asymptotic
// stability of (q_d, 0). M need not be known: only k. Certified when the reference is a set
// point and the controller's k-hat equals the robot's k over the joint range (sampled at
// configure() and after each change of the robot model, law_support.hpp); otherwise the reason
// says which fails. V is evaluated with the robot model's M (Theorem 3's V: the arm's energy),
// with the controller's M-hat only when no robot model is given; the report's equation says
// which. So an inertia-only model error leaves the certificate (k-hat = k) on the theorem's V.
#include <fmt/format.h>

#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class PdGravity final : public ControlLaw {
 public:
  std::string name() const override { return "pd_gravity"; }
  std::string description() const override { return "PD with gravity cancellation"; }
  std::string equation() const override { return "eq. 20, Theorem 3"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "N m/rad", ParameterShape::kMatrix, 0.0, 1e6, true, 10.0,
             "K1, symmetric positive definite stiffness"},
            {"kd", "N m s/rad", ParameterShape::kMatrix, 0.0, 1e5, true, 1.0,
             "K2, symmetric positive definite damping"}};
  }

 protected:
  ConfigureResult on_configure() override {
    k1_ = parameters().matrix("kp");
    k2_ = parameters().matrix("kd");
    gravity_ = gravity_differs_over_range(context());
    return {};
  }
  void on_robot_model() override { gravity_ = gravity_differs_over_range(context()); }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    return model::gravity(context().model, data(), s.q) - k2_ * s.qd - k1_ * (s.q - r.q);
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const Eigen::VectorXd e = s.q - r.q;
    LyapunovReport out;
    out.equation = "Theorem 3: V = 1/2 e^T K1 e + 1/2 q'^T M q', " + inertia_used(context());
    model::Data& d = context().robot_model ? robot_data() : data();
    out.value = 0.5 * e.dot(k1_ * e) +
                0.5 * s.qd.dot(model::mass_matrix(arm_model(context()), d, s.q) * s.qd);
    out.derivative = -s.qd.dot(k2_ * s.qd);  // with k-hat = k
    if (!is_set_point(r)) {
      out.reason = "the reference moves: Theorem 3 certifies set points only";
    } else if (gravity_) {
      out.reason = *gravity_;
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  Eigen::MatrixXd k1_, k2_;
  std::optional<std::string> gravity_;  // k-hat != k somewhere in the joint range
};

}  // namespace

std::unique_ptr<ControlLaw> make_pd_gravity() { return std::make_unique<PdGravity>(); }

}  // namespace arm::controller::detail
