// PD set-point control, Koditschek (1987), eq. (3), with the energy Lyapunov function of eq. (5).
//
//   tau = Kp (q_d - q) - Kd q'                                            (eq. 3, per joint)
//
// Koditschek (1987) writes it for the 1-DOF arm as u = w^2 (theta_d - x1) + 2 zeta w (0 - x2), so
// kp = w^2 [N m/rad] and kd = 2 zeta w [N m s/rad]; here both are per-joint diagonal gains. On a
// multi-joint arm this is exactly the "n decoupled PD controllers operating at each joint
// independently" of sec. 4.2.1 (eq. 20 without gravity cancellation): the same law, so it is
// registered once.
//
// Sign conventions: e = q - q_d; positive torque accelerates positive q; the spring pulls q
// towards q_d, the damper opposes q' (not q' - q_d': a set-point law).
//
// Lyapunov function (eq. 5, generalised with M(q)):
//   V = 1/2 q'^T M(q) q' + 1/2 e^T Kp e,
//   V' = -q'^T Kd q' - q'^T k(q)            (Corollary 3 removes 1/2 q'^T M' q' - q'^T B q')
// With no gravity torque (Koditschek (1987)'s horizontal pendulum) V' = -q'^T Kd q' <= 0 for ANY
// positive M, and LaSalle gives convergence: certified. Under gravity the term -q'^T k(q) has no
// sign and the arm settles where Kp e = -k(q): no certificate (a shifted-equilibrium energy would
// need a high-gain bound on Kp, not done here). The reason says so.
#include <fmt/format.h>

#include <cmath>

#include "arm/controller/pendulum_pd_bound.hpp"
#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class PdSetpoint final : public ControlLaw {
 public:
  std::string name() const override { return "pd_setpoint"; }
  std::string description() const override {
    return "PD set-point (decoupled joint PD), no gravity compensation";
  }
  std::string equation() const override { return "eq. 3 (and eq. 20 without k(q), sec. 4.2.1)"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "N m/rad", ParameterShape::kPerJoint, 0.0, 1e6, true, 10.0,
             "stiffness w^2 of eq. 3, per joint"},
            {"kd", "N m s/rad", ParameterShape::kPerJoint, 0.0, 1e5, true, 1.0,
             "damping 2 zeta w of eq. 3, per joint"}};
  }

 protected:
  ConfigureResult on_configure() override {
    kp_ = parameters().vector("kp");
    kd_ = parameters().vector("kd");
    check_gravity();
    return {};
  }
  void on_robot_model() override { check_gravity(); }
  // Sampled over the joint range (law_support.hpp), once per configuration or robot model.
  void check_gravity() {
    gravity_ = gravity_reason(context().model, data());
    if (!gravity_ && context().robot_model) {
      gravity_ = gravity_reason(*context().robot_model, robot_data());
    }
  }

 public:
  // Sec. 2.2.2 (eqs. 6-8 and Theorem 2) for the 1-DOF arm without gravity torque.
  std::optional<CertificateEnvelope> envelope(const EnvelopeRequest& q) const override {
    CertificateEnvelope out;
    out.equation = "sec. 2.2.2, eqs. 6-8, Theorem 2";
    const model::Model& m = arm_model(context());  // the arm's inertia, not the belief's
    if (m.dof() != 1) {
      out.reason = "eq. 8's envelope is for the 1-DOF arm";
      return out;
    }
    if (gravity_) {
      out.reason = "gravity acts on the joint: " + *gravity_;
      return out;
    }
    model::Data d(m);  // envelope() is const and rare (once per segment): a local workspace
    const double inertia = model::mass_matrix(m, d, Eigen::VectorXd::Zero(1))(0, 0);
    const double w = std::sqrt(kp_[0]), zeta = kd_[0] / (2.0 * w);
    const PendulumPdBound b =
        best_pendulum_pd_bound(inertia, w, zeta, q.disturbance_bound, q.e0_norm);
    out.valid = b.valid;
    out.reason = b.reason;
    const Envelope e = theorem2_envelope(b.bounds, q.e0_norm);
    out.decay_rate = e.decay_rate;
    out.chi = e.chi;
    out.ultimate = e.ultimate;
    return out;
  }

 protected:
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    return kp_.cwiseProduct(r.q - s.q) - kd_.cwiseProduct(s.qd);
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    // eq. 5's V is the arm's energy: the robot model's M and k when given.
    const model::Model& m = arm_model(context());
    model::Data& d = context().robot_model ? robot_data() : data();
    const Eigen::VectorXd e = s.q - r.q;
    LyapunovReport out;
    out.equation = "eq. 5: V = 1/2 q'^T M q' + 1/2 e^T Kp e, " + inertia_used(context());
    out.value =
        0.5 * s.qd.dot(model::mass_matrix(m, d, s.q) * s.qd) + 0.5 * e.dot(kp_.cwiseProduct(e));
    out.derivative = -s.qd.dot(kd_.cwiseProduct(s.qd)) - s.qd.dot(model::gravity(m, d, s.q));
    out.error_norm = std::sqrt(e.squaredNorm() + s.qd.squaredNorm());
    if (gravity_) {
      out.reason = "no certificate under gravity without compensation: " + *gravity_ +
                   "; V' = -q'^T Kd q' - q'^T k(q) has no sign and the arm settles at Kp e = -k(q)";
    } else if (!is_set_point(r)) {
      out.reason = "the reference moves: eq. 5 certifies set points only";
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  Eigen::VectorXd kp_, kd_;
  std::optional<std::string> gravity_;
};

}  // namespace

std::unique_ptr<ControlLaw> make_pd_setpoint() { return std::make_unique<PdSetpoint>(); }

}  // namespace arm::controller::detail
