// Adaptive computed torque, Koditschek (1987), sec. 5.3.1: the "appealing" law with M-hat^-1 from
// the current estimate, and the guard its failure needs.
//
// Reference model, joint by joint, integrated inside the law (like mrac_1dof):
//   x_m' = [0 I; -K1 -K2] x_m + [0; I] u_pc,   u_pc = q_d'' + K2 q_d' + K1 q_d,
// started at the reference (x_m(0) = (q_d, q_d')(0)) on activate(), so the model reproduces q_d.
// Law (the pole-placement generalisation u_d = k + B q' + M [-K1 q - K2 q' + u_pc] = H-bar p with
// the estimate in place of p):
//   a   = u_pc - K1 q - K2 q'
//   tau = M_g(q) a + h-hat(q, q'),   h-hat = Y(q, q', 0) p-hat   (= Y(q, q', a) p-hat unguarded)
//   p-hat' = Gamma H-bar^T M_g^-1 (K2/2 e1 + e2),   H-bar = Y(q, q', a),   e = x_m - x
// Signs: e = x_m - x (Koditschek (1987)'s), p~ = p - p-hat; Koditschek (1987) prints the adaptive
// law with this sign. M_g is the guarded M-hat: M-hat(q) is computed from the current p-hat
// (mass_matrix_of, valid for any p-hat, also an unphysical one), and THE GUARD raises every
// eigenvalue of M-hat below `inertia_floor` to that floor (the nearest matrix with eigenvalues >=
// floor; a non-finite M-hat becomes floor * I). The guarded matrix is used both in the command and
// in M-hat^-1 of the adaptive law, so |M_g^-1| <= 1/floor and the command stays finite while p-hat
// is finite; each step the guard acts counts as an intervention
// (parameter_estimate()->interventions).
//
// Lyapunov function: none. Koditschek (1987): with M-hat^-1 in place of M^-1 "it is no longer
// obvious how to demonstrate convergence", and M-hat need not stay invertible. The law reports the
// extended candidate V = 1/2 e^T P_m e + 1/2 p~^T Gamma^-1 p~ (P_m = [K1 K2/2; K2/2 I]) for a
// person to watch, never certified. No joint acceleration is needed (H-bar has the commanded a, not
// q''). The Craig-Hsu-Sastry variant, which does converge, is craig_hsu_sastry.
#include <fmt/format.h>

#include "adaptive_support.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/parameters.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class AdaptiveComputedTorque final : public ComputedTorqueAdaptiveLaw {
 public:
  std::string name() const override { return "adaptive_computed_torque"; }
  std::string description() const override {
    return "adaptive computed torque with M-hat^-1 of the estimate, guarded (no convergence proof)";
  }
  std::string equation() const override { return "sec. 5.3.1 (adaptive computed torque)"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return gain_specs("reference model");
  }

 protected:
  ConfigureResult on_configure() override { return configure_gains(); }
  void on_activate(const JointState& /*s*/, const Reference& r) override {
    reset_estimate();
    const int n = context().model.dof();
    qm_ = r.q;
    vm_ = reference_velocity(r, n);
    qm_used_ = qm_;
    vm_used_ = vm_;
  }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const Eigen::VectorXd u_pc = reference_acceleration(r, n) +
                                 k2_.cwiseProduct(reference_velocity(r, n)) + k1_.cwiseProduct(r.q);
    const Eigen::VectorXd a = u_pc - k1_.cwiseProduct(s.q) - k2_.cwiseProduct(s.qd);
    const model::Model& m = context().model;
    const GuardedInertia g = guard_inertia(mass_matrix_of(m, data(), s.q, p_hat_), floor_);
    if (g.changed) ++interventions_;
    const Eigen::VectorXd h_hat =
        model::regressor(m, data(), s.q, s.qd, Eigen::VectorXd::Zero(n)) * p_hat_;
    Eigen::VectorXd tau = g.m * a + h_hat;
    const Eigen::MatrixXd h_bar = model::regressor(m, data(), s.q, s.qd, a);
    const Eigen::VectorXd rate = 0.5 * k2_.cwiseProduct(qm_ - s.q) + (vm_ - s.qd);  // K2/2 e1 + e2
    p_hat_used_ = p_hat_;
    qm_used_ = qm_;
    vm_used_ = vm_;
    p_hat_ += context().dt * gamma_diag_.cwiseProduct(h_bar.transpose() * (g.inverse * rate));
    const double dt = context().dt;
    vm_ += dt * (-k1_.cwiseProduct(qm_) - k2_.cwiseProduct(vm_) + u_pc);
    qm_ += dt * vm_;
    return tau;
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& /*r*/) override {
    const Eigen::VectorXd e1 = qm_used_ - s.q;
    const Eigen::VectorXd e2 = vm_used_ - s.qd;
    LyapunovReport out;
    out.unit = "rad^2/s^2";
    out.equation = "sec. 5.3.1: V = 1/2 e^T P_m e + 1/2 p~^T Gamma^-1 p~ (candidate, no proof)";
    out.value = 0.5 * reference_model_p(k1_, k2_, e1, e2);
    const auto p_err = estimate_error(p_hat_used_);
    if (p_err && gamma_ > 0.0) out.value += parameter_energy(*p_err);
    out.error_norm = std::sqrt(e1.squaredNorm() + e2.squaredNorm());
    out.reason =
        "no certificate: with M-hat^-1 in the adaptive law Koditschek (1987) (sec. 5.3.1) has no "
        "convergence proof; see craig_hsu_sastry";
    return out;
  }

 private:
  Eigen::VectorXd qm_, vm_, qm_used_, vm_used_;
};

}  // namespace

std::unique_ptr<ControlLaw> make_adaptive_computed_torque() {
  return std::make_unique<AdaptiveComputedTorque>();
}

}  // namespace arm::controller::detail
