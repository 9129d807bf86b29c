// Pole placement with known inertia, Koditschek (1987), eq. (10), sec. 2.2.3.
//
//   tau = -M-hat (K1 (q - q_d) + K2 q')                                         (eq. 10)
//
// Where the code differs from the print: the scan prints u = M (k1 theta + k2 theta'), which
// with b = [0, 1/M]^T would give the closed loop [[0, 1], [+k1, +k2]]; the matrix A2 the text
// derives from it, [[0, 1], [-k1, -k2]], and its eigenvalues -(k2 +- sqrt(k2^2 - 4 k1))/2 need
// the minus sign used here. theta is measured from the set point (e = q - q_d).
//
// The law needs Koditschek (1987)'s LTI arm of 2.1, M q'' = tau with constant M and no gravity:
// only there does multiplying by M-hat place the poles. configure() refuses any other robot, with
// the reason (the multi-joint generalisation is computed torque, eq. 32).
//
// Gains per joint: k1 [1/s^2], k2 [1/s]; the closed loop of joint i is e'' + k2 e' + k1 e = 0,
// poles -(k2 +- sqrt(k2^2 - 4 k1))/2.
//
// Lyapunov function (the one of sec. 2.3.3 for A2):
//   V = 1/2 q'^T q' + 1/2 e^T K1 e   [rad^2/s^2, energy per unit inertia],  V' = -q'^T K2 q'
// exact when M-hat = M; certified for set points when the controller's model is the robot's.
#include <fmt/format.h>

#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class PolePlacement final : public ControlLaw {
 public:
  std::string name() const override { return "pole_placement"; }
  std::string description() const override { return "pole placement with known inertia"; }
  std::string equation() const override { return "eq. 10"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"k1", "1/s^2", ParameterShape::kPerJoint, 0.0, 1e8, true, 100.0,
             "product of the two poles (natural frequency squared)"},
            {"k2", "1/s", ParameterShape::kPerJoint, 0.0, 1e4, true, 20.0,
             "minus the sum of the two poles (2 zeta w_n)"}};
  }

 protected:
  ConfigureResult on_configure() override {
    if (auto why = not_lti_reason(context().model, data())) {
      return {false, fmt::format("law 'pole_placement' needs the LTI arm M q'' = tau of sec. 2.1 "
                                 "(constant M, no gravity): {}",
                                 *why)};
    }
    k1_ = parameters().vector("k1");
    k2_ = parameters().vector("k2");
    m_hat_ = model::mass_matrix(context().model, data(), Eigen::VectorXd::Zero(k1_.size()));
    mismatch_ = dynamics_differ_over_range(context());
    return {};
  }
  void on_robot_model() override { mismatch_ = dynamics_differ_over_range(context()); }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    return -m_hat_ * (k1_.cwiseProduct(s.q - r.q) + k2_.cwiseProduct(s.qd));
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const Eigen::VectorXd e = s.q - r.q;
    LyapunovReport out;
    out.equation = "sec. 2.3.3: V = 1/2 q'^T q' + 1/2 e^T K1 e (for A2 of eq. 10)";
    out.unit = "rad^2/s^2";
    out.value = 0.5 * s.qd.squaredNorm() + 0.5 * e.dot(k1_.cwiseProduct(e));
    out.derivative = -s.qd.dot(k2_.cwiseProduct(s.qd));
    if (!is_set_point(r)) {
      out.reason = "the reference moves: eq. 10 places the poles of a set-point loop";
    } else if (mismatch_) {
      out.reason = "no certificate: the poles are placed only if M-hat = M; " + *mismatch_;
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  Eigen::VectorXd k1_, k2_;
  Eigen::MatrixXd m_hat_;
  std::optional<std::string> mismatch_;  // the dynamics differ somewhere in the joint range
};

}  // namespace

std::unique_ptr<ControlLaw> make_pole_placement() { return std::make_unique<PolePlacement>(); }

}  // namespace arm::controller::detail
