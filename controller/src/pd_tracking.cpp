// High-gain PD tracking of an unknown reference, seed eq. (27), sec. 5.1.2.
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
// (exact gravity; q_r' taken from the reference when it carries one, else zero). For a set
// point it certifies convergence (Theorem 3). For a moving reference Theorem 4 bounds the
// error in an envelope built from Proposition 5's quadratic V with gamma_0 of eq. 26; that
// envelope is computed by theorem4_envelope() (tracking_envelope.hpp, tested against closed
// loops), but this law's on-line report does not carry it yet (it needs |e(0)| and delta_0 from
// the reference: the Lyapunov report of issue 6), so a moving reference is reported without a
// certificate.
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
    // The bounds Theorem 4 needs, over the joint range (seeded samples: an estimate of the
    // suprema from below, see tracking_envelope.hpp).
    const model::InertiaBounds ib = model::sample_inertia_bounds(context().model, 500, 1);
    nu_m_ = ib.smallest;
    mu_m_ = ib.largest;
    mu_hat_ = sample_coriolis_bound(context().model, 500, 2);
    gravity_ok_ = !gravity_mismatch_reason(context(), data(), robot_data(),
                                           Eigen::VectorXd::Zero(context().model.dof()));
    return {};
  }

 public:
  std::optional<CertificateEnvelope> envelope(const EnvelopeRequest& q) const override {
    CertificateEnvelope out;
    out.equation = "Theorem 4, Proposition 5, eq. 26";
    if (!gravity_ok_) {
      out.reason = "k-hat differs from the robot's k: the error system of eq. 28 does not hold";
      return out;
    }
    const double w = std::sqrt(kp_), zeta = kd_ / (2.0 * w);
    const TrackingEnvelope t = theorem4_envelope(
        {w, zeta, nu_m_, mu_m_, mu_hat_, q.domain_radius, q.reference_speed_bound}, q.e0_norm);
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
    out.equation = "Theorem 3 energy with K1 = w^2 I, K2 = 2 w zeta I (eq. 27)";
    out.value = 0.5 * s.qd.dot(model::mass_matrix(context().model, data(), s.q) * s.qd) +
                0.5 * kp_ * e.squaredNorm();
    out.derivative = -kd_ * s.qd.squaredNorm() - kp_ * e.dot(reference_velocity(r, n));
    out.error_norm = std::sqrt(e.squaredNorm() + s.qd.squaredNorm());  // e = (q - q_r, q')
    if (!is_set_point(r)) {
      out.reason =
          "the reference moves: V is not a Lyapunov function here; Theorem 4's envelope "
          "(Proposition 5, eq. 26) is the certificate";
    } else if (auto g = gravity_mismatch_reason(context(), data(), robot_data(), s.q)) {
      out.reason = *g;
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  double kp_ = 0.0, kd_ = 0.0;
  double nu_m_ = 0.0, mu_m_ = 0.0, mu_hat_ = 0.0;
  bool gravity_ok_ = false;
};

}  // namespace

std::unique_ptr<ControlLaw> make_pd_tracking() { return std::make_unique<PdTracking>(); }

}  // namespace arm::controller::detail
