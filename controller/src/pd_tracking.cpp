// High-gain PD tracking of an unknown reference, Koditschek (1987), eq. (27), sec. 5.1.2.
//
//   tau = k-hat(q) + w^2 (q_r(t) - q) - 2 w zeta q'                             (eq. 27)
//
// Where the code differs from the print: the scan prints tau = k(q) - w^2 [q_d(t) - q] - ...,
// a spring that pushes away from the reference; Proposition 5's error system
// e' = [[0, I], [-M^-1 w^2, -2 M^-1 w zeta]] e needs the plus sign used here. The damping acts on
// q' alone: the reference's derivatives are "unknown" (only a bound ||q_r'|| <= delta_0 is
// assumed), so the law never reads reference.qd or qdd. Gains: kp = w^2 [N m/rad] and
// kd = 2 w zeta [N m s/rad], scalars as in Proposition 5 (gain matrices w^2 I, 2 w zeta I).
//
// Lyapunov function reported: the energy of Theorem 3 with K1 = w^2 I, K2 = 2 w zeta I,
//   V = 1/2 q'^T M q' + 1/2 w^2 |q - q_r|^2,   V' = -2 w zeta |q'|^2 - w^2 (q - q_r)^T q_r'
// (exact gravity; q_r' taken from the reference when it carries one, else zero), M the robot
// model's (the controller's M-hat when none is given; the equation text says which). For a set
// point it certifies convergence (Theorem 3) when k-hat = k over the joint range (sampled,
// law_support.hpp). For a moving reference Theorem 4 bounds the error in an envelope built from
// Proposition 5's quadratic V with gamma_0 of eq. 26 (envelope(), which the node checks on-line);
// its constants nu_M, mu_M, mu_hat are the robot model's, sampled with a safety margin
// (sampled_arm_bounds), and follow a change of the robot model.
#include <fmt/format.h>

#include <cmath>

#include "arm/controller/tracking_envelope.hpp"
#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class PdTracking final : public ControlLaw {
 public:
  std::string name() const override { return "pd_tracking"; }
  std::string description() const override {
    return "high-gain PD tracking with gravity cancellation, unknown reference derivatives";
  }
  std::string equation() const override { return "eq. 27, Proposition 5, Theorem 4"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "N m/rad", ParameterShape::kScalar, 0.0, 1e6, true, 10.0,
             "w^2 of eq. 27, the same on every joint"},
            {"kd", "N m s/rad", ParameterShape::kScalar, 0.0, 1e5, true, 1.0,
             "2 w zeta of eq. 27, the same on every joint"}};
  }

 protected:
  ConfigureResult on_configure() override {
    kp_ = parameters().scalar("kp");
    kd_ = parameters().scalar("kd");
    check_hypotheses();
    return {};
  }
  void on_robot_model() override { check_hypotheses(); }
  // The bounds Theorem 4 needs, of the arm (the robot model's), over the joint range, and k-hat = k
  // over it: once per configuration or change of the robot model.
  void check_hypotheses() {
    bounds_ = sampled_arm_bounds(arm_model(context()));
    gravity_ = gravity_differs_over_range(context());
  }

 public:
  std::optional<CertificateEnvelope> envelope(const EnvelopeRequest& q) const override {
    CertificateEnvelope out;
    out.equation = "Theorem 4, Proposition 5, eq. 26 (" + bounds_.describe() + ")";
    if (gravity_) {
      out.reason = "the error system of eq. 28 does not hold: " + *gravity_;
      return out;
    }
    const double w = std::sqrt(kp_), zeta = kd_ / (2.0 * w);
    const TrackingEnvelope t =
        theorem4_envelope({w, zeta, bounds_.nu_M, bounds_.mu_M, bounds_.mu_hat, q.domain_radius,
                           q.reference_speed_bound},
                          q.e0_norm);
    out.valid = t.valid;
    out.reason = t.reason;
    out.decay_rate = t.envelope.decay_rate;
    out.chi = t.envelope.chi;
    out.ultimate = t.envelope.ultimate;
    return out;
  }

 protected:
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    return model::gravity(context().model, data(), s.q) + kp_ * (r.q - s.q) - kd_ * s.qd;
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const Eigen::VectorXd e = s.q - r.q;
    LyapunovReport out;
    out.equation =
        "Theorem 3 energy with K1 = w^2 I, K2 = 2 w zeta I (eq. 27), " + inertia_used(context());
    model::Data& d = context().robot_model ? robot_data() : data();
    out.value = 0.5 * s.qd.dot(model::mass_matrix(arm_model(context()), d, s.q) * s.qd) +
                0.5 * kp_ * e.squaredNorm();
    out.derivative = -kd_ * s.qd.squaredNorm() - kp_ * e.dot(reference_velocity(r, n));
    out.error_norm = std::sqrt(e.squaredNorm() + s.qd.squaredNorm());  // e = (q - q_r, q')
    if (!is_set_point(r)) {
      out.reason =
          "the reference moves: V is not a Lyapunov function here; Theorem 4's envelope "
          "(Proposition 5, eq. 26) is the certificate";
    } else if (gravity_) {
      out.reason = *gravity_;
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  double kp_ = 0.0, kd_ = 0.0;
  ArmBounds bounds_;
  std::optional<std::string> gravity_;  // k-hat != k somewhere in the joint range
};

}  // namespace

std::unique_ptr<ControlLaw> make_pd_tracking() { return std::make_unique<PdTracking>(); }

}  // namespace arm::controller::detail
