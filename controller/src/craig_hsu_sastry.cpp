// Adaptive computed torque after Craig, Hsu and Sastry (1987), Koditschek (1987), sec. 5.3.1 [62]:
// the inverse dynamics precompensator, the true joint acceleration in the regressor, and parameter
// projection onto a bounded region.
//
//   e = q_d - q (Koditschek (1987)'s sign),   a = q_d'' + K2 e' + K1 e
//   tau = M_g(q) a + h-hat(q, q'),   h-hat = Y(q, q', 0) p-hat     (= Y(q, q', a) p-hat unguarded)
//   p-hat' = Gamma Y*^T M_g^-1 (K2/2 e + e'),   Y* = Y(q, q', q''_f),   then p-hat := Proj(p-hat)
// Error equation: M-hat (a - q'') = Y(q, q', q'') p~ with p~ = p - p-hat, i.e.
//   e'' + K2 e' + K1 e = M-hat^-1 Y* p~                                  (Koditschek (1987)'s error
//   system)
// WHERE q'' COMES FROM: a filter inside the law. The measured q' is differenced over the control
// period and low-passed (first order, cutoff `accel_cutoff` Hz): q''_f. With the in-process
// plant's exact q' the difference is the acceleration of the previous period (one period late);
// with a noisy sensor the cutoff trades noise for lag.
// PROJECTION (Koditschek (1987)'s "arresting the adaptation when p-hat leaves a pre-determined
// compact region"): p-hat is clipped entry by entry to the box p0 +- r scale, p0 the initial
// estimate (the controller's model), r = `region_radius`, scale_i = |p0_i| + the mean |p0| over the
// entries of the same kind (mass, first moment, inertia) of all bodies (parameter_scale). Clipping
// onto a box is the Euclidean projection for diagonal Gamma, so when the true p lies in the box it
// can only decrease |p~|^2_Gamma^-1. The box does not by itself keep M-hat positive definite, so
// the law keeps the same guard as adaptive_computed_torque (eigenvalues of M-hat raised to
// `inertia_floor`).
//
// The proof needs M-hat(q) positive definite along the whole motion (M-hat^-1 in the error
// equation); the box does not ensure it. Once the guard has had to act (an eigenvalue of M-hat
// below `inertia_floor`), the motion since activation is no longer the proof's: V is not bounded
// by its value at activation any more (measured on the 2-link at gamma = 0.3: the guard acts
// 0.352 s in, V jumps from 0.31 to 12.4, 46 times its start, and then falls while every report
// said CERTIFIED). So the law reports no certificate from the first guard action until it is
// activated again, with the time and the eigenvalue in the reason.
// Lyapunov function (P_m = [K1 K2/2; K2/2 I] joint by joint, needs 4 K1 > K2^2):
//   V = 1/2 E^T P_m E + 1/2 p~^T Gamma^-1 p~,  E = (e, e')      [rad^2/s^2]
//   V' = -E^T Q E + (K2/2 e + e')^T M-hat^-1 Y* p~ - p~^T Gamma^-1 p-hat' = -E^T Q E <= 0
// (with projection, V' <= that). Certified when the robot's model is known, its p lies in the box,
// and the guard did not act at this state; the filter's lag (q''_f for q'') is outside the proof.
#include <fmt/format.h>

#include <cmath>
#include <optional>

#include "adaptive_support.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/parameters.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class CraigHsuSastry final : public ComputedTorqueAdaptiveLaw {
 public:
  std::string name() const override { return "craig_hsu_sastry"; }
  std::string description() const override {
    return "adaptive computed torque with measured acceleration and parameter projection";
  }
  std::string equation() const override {
    return "sec. 5.3.1, Craig-Hsu-Sastry: p-hat' = Gamma Y*^T M-hat^-1 (K2/2 e + e'), projected";
  }
  std::vector<ParameterSpec> parameter_specs() const override {
    std::vector<ParameterSpec> specs = gain_specs("error system");
    specs.insert(specs.end(),
                 {{"region_radius", "-", ParameterShape::kScalar, 0.0, 1e3, true, 1.0,
                   "half-width of the projection box, relative: p0 +- r scale"},
                  {"accel_cutoff", "Hz", ParameterShape::kScalar, 0.0, 1e5, true, 100.0,
                   "cutoff of the first-order filter on the differenced q' (the q'' estimate)"}});
    return specs;
  }

 protected:
  ConfigureResult on_configure() override {
    if (ConfigureResult r = configure_gains(); !r.ok) return r;  // nothing else can fail
    const double radius = parameters().scalar("region_radius");
    const double tau_f = 1.0 / (2.0 * M_PI * parameters().scalar("accel_cutoff"));
    alpha_ = context().dt / (tau_f + context().dt);
    // The box about the controller's model's parameters.
    const Eigen::VectorXd p0 = model::parameters(context().model);
    const Eigen::VectorXd half = radius * parameter_scale(context().model);
    lower_ = p0 - half;
    upper_ = p0 + half;
    return {};
  }
  void on_activate(const JointState& s, const Reference& /*r*/) override {
    reset_estimate();
    qdd_f_ = Eigen::VectorXd::Zero(s.qd.size());
    qd_prev_ = s.qd;
    guard_acted_ = false;
    activated_at_ = s.time;
    first_guard_.reset();
  }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const double dt = context().dt;
    const Eigen::VectorXd e = r.q - s.q;
    const Eigen::VectorXd ed = reference_velocity(r, n) - s.qd;
    const Eigen::VectorXd a =
        reference_acceleration(r, n) + k2_.cwiseProduct(ed) + k1_.cwiseProduct(e);
    // q'' from the filter: differenced q', first-order low pass.
    qdd_f_ += alpha_ * ((s.qd - qd_prev_) / dt - qdd_f_);
    qd_prev_ = s.qd;
    const model::Model& m = context().model;
    const GuardedInertia g = guard_inertia(mass_matrix_of(m, data(), s.q, p_hat_), floor_);
    guard_acted_ = g.changed;
    if (g.changed) ++interventions_;
    if (g.changed && !first_guard_) first_guard_ = {s.time - activated_at_, g.smallest_eigenvalue};
    const Eigen::VectorXd h_hat =
        model::regressor(m, data(), s.q, s.qd, Eigen::VectorXd::Zero(n)) * p_hat_;
    Eigen::VectorXd tau = g.m * a + h_hat;
    const Eigen::MatrixXd y_star = model::regressor(m, data(), s.q, s.qd, qdd_f_);
    p_hat_used_ = p_hat_;
    const Eigen::VectorXd rate = 0.5 * k2_.cwiseProduct(e) + ed;
    p_hat_ += dt * gamma_diag_.cwiseProduct(y_star.transpose() * (g.inverse * rate));
    const Eigen::VectorXd clipped = p_hat_.cwiseMax(lower_).cwiseMin(upper_);
    if (clipped != p_hat_) ++interventions_;
    p_hat_ = clipped;
    return tau;
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const Eigen::VectorXd e = r.q - s.q;
    const Eigen::VectorXd ed = reference_velocity(r, n) - s.qd;
    LyapunovReport out;
    out.unit = "rad^2/s^2";
    out.equation = "Craig-Hsu-Sastry: V = 1/2 E^T P_m E + 1/2 p~^T Gamma^-1 p~";
    out.value = 0.5 * reference_model_p(k1_, k2_, e, ed);
    out.derivative = -reference_model_q(k1_, k2_, e, ed);
    out.error_norm = std::sqrt(e.squaredNorm() + ed.squaredNorm());
    const auto p_err = estimate_error(p_hat_used_);
    if (p_err && gamma_ > 0.0) out.value += parameter_energy(*p_err);
    if (!p_err) {
      out.reason = "no robot model: the parameter error p-hat - p, part of V, is unknown";
      return out;
    }
    const Eigen::VectorXd p = p_hat_used_ - *p_err;
    if ((p.array() < lower_.array()).any() || (p.array() > upper_.array()).any()) {
      out.reason = "the robot's parameters lie outside the projection box: no certificate";
    } else if (guard_acted_) {
      out.reason = "the M-hat guard acted at this state: the error equation is not the proof's";
    } else if (first_guard_) {
      out.reason = fmt::format(
          "M-hat lost positive definiteness {:.4g} s after activation (smallest eigenvalue {:.4g} "
          "kg m^2, raised to the floor {:.4g}): the proof needs M-hat > 0 along the whole motion, "
          "so V is no longer bounded by its start; no certificate until the law is activated "
          "again",
          first_guard_->time, first_guard_->eigenvalue, floor_);
    } else if (gamma_ <= 0.0 && p_err->norm() > 0.0) {
      out.reason = "gamma = 0 with a parameter error: no adaptation, no certificate";
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  Eigen::VectorXd lower_, upper_, qdd_f_, qd_prev_;
  double alpha_ = 1.0;
  bool guard_acted_ = false;
  double activated_at_ = 0.0;  // [s] the state time at activation
  struct FirstGuard {
    double time = 0.0;        // [s] since activation
    double eigenvalue = 0.0;  // [kg m^2] smallest of the unguarded M-hat then
  };
  std::optional<FirstGuard> first_guard_;  // the first guard action since activation
};

}  // namespace

std::unique_ptr<ControlLaw> make_craig_hsu_sastry() { return std::make_unique<CraigHsuSastry>(); }

}  // namespace arm::controller::detail
