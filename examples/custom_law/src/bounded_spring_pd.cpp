// PD plus gravity cancellation with a bounded spring: Koditschek (1987), sec. 4.2.2's law
//
//   tau = k-hat(q) - K2 q' - D_q eps~(q)^T                                    (sec. 4.2.2)
//
// with the joint-space potential eps~(q) = sum_j kp_j c^2 log cosh((q_j - q_d,j) / c), so that
//
//   tau_j = k-hat_j(q) - kd_j q'_j - kp_j c tanh((q_j - q_d,j) / c).
//
// Near the set point (|e| << c) this is eq. 20's PD plus gravity with K1 = diag(kp); far from it
// the spring's torque saturates at kp_j c per joint, so a large step asks for no more than that.
// The scan prints the law with + signs; the minus signs used here are the ones for which the
// Lyapunov argument below holds with the correct dynamics M q'' + B q' + k = tau (eq. 16).
//
// Lyapunov function (Theorem 3's proof with eps~ in place of 1/2 e^T K1 e):
//   V  = eps~(q) + 1/2 q'^T M(q) q'                                      [J]
//   V' = -q'^T K2 q' + q'^T (k-hat(q) - k(q))
// using x2^T (1/2 M' - B) x2 = 0 (Corollary 3). With exact gravity V' = -q'^T K2 q' <= 0; eps~ is
// positive definite about q_d and grows like |e|, so V is radially unbounded, and LaSalle gives
// global asymptotic stability of (q_d, 0) as in Theorem 3. Certified when the reference is a
// set point and k-hat = k at q = 0 and 32 reproducible configurations inside the joint limits;
// V is evaluated with the robot model's M when the context gives one.
#include "bounded_spring_pd.hpp"

#include <cmath>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "arm/model/data.hpp"
#include "arm/model/dynamics.hpp"

namespace custom_law {
namespace {

using arm::controller::ConfigureResult;
using arm::controller::ControlLaw;
using arm::controller::JointState;
using arm::controller::LyapunovReport;
using arm::controller::ParameterShape;
using arm::controller::ParameterSpec;
using arm::controller::Reference;

// log cosh x without overflow: |x| + log(1 + exp(-2|x|)) - log 2.
double log_cosh(double x) {
  const double a = std::abs(x);
  return a + std::log1p(std::exp(-2.0 * a)) - std::log(2.0);
}

bool is_set_point(const Reference& r) {
  const auto zero = [](const Eigen::VectorXd& v) { return v.size() == 0 || v.isZero(0.0); };
  return zero(r.qd) && zero(r.qdd);
}

// Why k-hat differs from the robot's k (at q = 0 and 32 configurations drawn uniformly inside
// the joint limits, infinite limits clamped to [-pi, pi]); nullopt if they agree to
// 1e-9 N m + 1e-9 of |k| (the RNEA's rounding is ~1e-15 relative; a payload is orders larger).
std::optional<std::string> gravity_error(const arm::controller::ControlContext& c) {
  if (!c.robot_model) return std::nullopt;
  const arm::model::Model& robot = *c.robot_model;
  arm::model::Data own(c.model), truth(robot);
  std::mt19937 rng(1987);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(c.model.dof());
  for (int k = 0; k <= 32; ++k) {
    if (k > 0) {
      for (int j = 0; j < q.size(); ++j) {
        const auto& joint = robot.bodies[static_cast<std::size_t>(j)].joint;
        const double lo = std::isfinite(joint.lower) ? joint.lower : -M_PI;
        const double hi = std::isfinite(joint.upper) ? joint.upper : M_PI;
        q[j] = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
    }
    const Eigen::VectorXd k_hat = arm::model::gravity(c.model, own, q);
    const Eigen::VectorXd k_true = arm::model::gravity(robot, truth, q);
    const double diff = (k_hat - k_true).cwiseAbs().maxCoeff();
    if (diff > 1e-9 + 1e-9 * k_true.cwiseAbs().maxCoeff()) {
      std::ostringstream out;
      out << "k-hat differs from the robot's k by " << diff << " N m at q = [" << q.transpose()
          << "]: Theorem 3's argument needs exact gravity cancellation";
      return out.str();
    }
  }
  return std::nullopt;
}

class BoundedSpringPd final : public ControlLaw {
 public:
  std::string name() const override { return kBoundedSpringPd; }
  std::string description() const override {
    return "PD plus gravity cancellation with a bounded (log cosh) spring";
  }
  std::string equation() const override {
    return "sec. 4.2.2 with a log cosh potential, Theorem 3";
  }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "N m/rad", ParameterShape::kPerJoint, 0.0, 1e6, true, 10.0,
             "spring stiffness at the set point, per joint"},
            {"kd", "N m s/rad", ParameterShape::kPerJoint, 0.0, 1e5, true, 1.0,
             "K2 = diag(kd), damping per joint"},
            {"width", "rad", ParameterShape::kScalar, 0.0, 10.0, true, 0.5,
             "c: the spring is linear for |e| << c; its torque saturates at kp c"}};
  }

 protected:
  ConfigureResult on_configure() override {
    kp_ = parameters().vector("kp");
    kd_ = parameters().vector("kd");
    width_ = parameters().scalar("width");
    gravity_ = gravity_error(context());
    return {};
  }
  void on_robot_model() override { gravity_ = gravity_error(context()); }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    const Eigen::VectorXd e = s.q - r.q;
    const Eigen::VectorXd spring = kp_.cwiseProduct((e / width_).array().tanh().matrix()) * width_;
    return arm::model::gravity(context().model, data(), s.q) - kd_.cwiseProduct(s.qd) - spring;
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const Eigen::VectorXd e = s.q - r.q;
    double potential = 0.0;
    for (int j = 0; j < e.size(); ++j)
      potential += kp_[j] * width_ * width_ * log_cosh(e[j] / width_);
    const bool robot = context().robot_model.has_value();
    const arm::model::Model& m = robot ? *context().robot_model : context().model;
    arm::model::Data& d = robot ? robot_data() : data();
    LyapunovReport out;
    out.equation =
        std::string("sec. 4.2.2, Theorem 3: V = sum kp c^2 log cosh(e/c) + 1/2 q'^T M q', ") +
        (robot ? "M of the robot model" : "M-hat of the controller's model");
    out.value = potential + 0.5 * s.qd.dot(arm::model::mass_matrix(m, d, s.q) * s.qd);
    out.derivative = -s.qd.dot(kd_.cwiseProduct(s.qd));  // with k-hat = k
    if (!is_set_point(r)) {
      out.reason = "the reference moves: Theorem 3's argument certifies set points only";
    } else if (gravity_) {
      out.reason = *gravity_;
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  Eigen::VectorXd kp_, kd_;
  double width_ = 0.5;
  std::optional<std::string> gravity_;
};

}  // namespace

std::unique_ptr<ControlLaw> make_bounded_spring_pd() { return std::make_unique<BoundedSpringPd>(); }

}  // namespace custom_law
