// Resolved acceleration: computed torque with h = g, the task-space version of eq. 32
// (sec. 5.2.1, Luh, Walker and Paul 1980, Koditschek (1987)'s [58]).
//
//   a   = w_r'' - kd (J q' - w_r') - kp e_w                 (eq. 31 in task coordinates)
//   q'' = J#(q) (a - J'(q, q') q') + (I - J# J) (-kn q')    (eq. 32: Dh^-1 [v_d - (Dh)' x2])
//   tau = M-hat(q) q'' + B-hat q' + k-hat                   (eq. 32)
//
// Task coordinates w: the end-effector pose, 6 rows (linear then angular, base axes, the model
// library's geometric Jacobian J). e_w = [p - p_r ; rotation vector of R R_r^T]. The reference
// comes from reference.task, or, when absent, from the joint reference through the kinematics
// (w_r = g(q_r), w_r' = J(q_r) q_r', w_r'' = J q_r'' + J' q_r'), so the law also runs on
// joint-space trajectories.
//
// Kinematic singularities (Koditschek (1987): "the condition fails at the kinematic singularities
// ... such a transformation may be impracticable"): Dh^-1 is replaced by the damped least-squares
// inverse J# = (J^T J + l^2 I)^-1 J^T (n <= 6) or J^T (J J^T + l^2 I)^-1 (n > 6) with the
// variable damping of Nakamura and Hanafusa (1986): l^2 = (1 - (s/s0)^2) l_max^2 when the
// smallest singular value s of J is below s0, else 0. Near a singularity the law therefore
// trades exactness for bounded torque: the tracking error grows along the singular direction,
// the torque stays finite. Redundant arms (n > 6) damp their null-space motion with gain kn.
//
// Signs: e = current - reference; positive torque accelerates positive q.
//
// Lyapunov function (the linearised task error e_w'' + kd e_w' + kp e_w = 0):
//   V = 1/2 |J q' - w_r'|^2 + 1/2 kp |e_w|^2   [task units^2/s^2],  V' = -kd |J q' - w_r'|^2.
// Certified only where the linearisation is exact: a 6-DOF arm, s >= s0 (no damping), the
// controller's model equal to the robot's. The orientation part is local: the rotation vector's
// derivative equals the angular-velocity error to first order in its size.
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>

#include "arm/model/dynamics.hpp"
#include "arm/model/kinematics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

Vector6d pose_error(const Eigen::Isometry3d& x, const Eigen::Isometry3d& r) {
  Vector6d e;
  e.head<3>() = x.translation() - r.translation();
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(x.linear() * r.linear().transpose()));
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

class ResolvedAcceleration final : public ControlLaw {
 public:
  std::string name() const override { return "resolved_acceleration"; }
  std::string description() const override {
    return "resolved acceleration (computed torque with h = g), damped near singularities";
  }
  std::string equation() const override { return "eq. 32 with h = g (sec. 5.2.1)"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "1/s^2", ParameterShape::kScalar, 0.0, 1e8, true, 100.0,
             "task-space position gain (w_n^2)"},
            {"kd", "1/s", ParameterShape::kScalar, 0.0, 1e4, true, 20.0,
             "task-space velocity gain (2 zeta w_n)"},
            {"singular_value_threshold", "m/rad", ParameterShape::kScalar, 0.0, 10.0, true, 0.05,
             "s0: damping starts when the smallest singular value of J falls below it"},
            {"max_damping", "m/rad", ParameterShape::kScalar, 0.0, 10.0, true, 0.05,
             "l_max: damping at a singularity"},
            {"null_space_damping", "1/s", ParameterShape::kScalar, 0.0, 1e4, true, 10.0,
             "kn: damping of self-motion on redundant arms"}};
  }

 protected:
  ConfigureResult on_configure() override {
    kp_ = parameters().scalar("kp");
    kd_ = parameters().scalar("kd");
    s0_ = parameters().scalar("singular_value_threshold");
    l_max_ = parameters().scalar("max_damping");
    kn_ = parameters().scalar("null_space_damping");
    mismatch_ = dynamics_differ_over_range(context());
    return {};
  }
  void on_robot_model() override { mismatch_ = dynamics_differ_over_range(context()); }

  // The task reference and the task errors at the state; fills smallest_ and the Jacobian.
  void task_errors(const JointState& s, const Reference& r, Vector6d& e, Vector6d& ed,
                   Vector6d& a_r) {
    const model::Model& m = context().model;
    const int n = m.dof();
    TaskReference w;
    if (r.task) {
      w = *r.task;
    } else {
      const Eigen::VectorXd qd_r = reference_velocity(r, n);
      w.pose = model::end_effector_pose(m, data(), r.q);
      const Eigen::MatrixXd j_r = model::end_effector_jacobian(m, data(), r.q);
      w.velocity = j_r * qd_r;
      w.acceleration = j_r * reference_acceleration(r, n) +
                       model::jacobian_dot_times_velocity(m, data(), r.q, qd_r);
    }
    e = pose_error(model::end_effector_pose(m, data(), s.q), w.pose);
    j_ = model::end_effector_jacobian(m, data(), s.q);
    ed = j_ * s.qd - w.velocity;
    a_r = w.acceleration;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j_);
    smallest_ = svd.singularValues().minCoeff();
  }

  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    const model::Model& m = context().model;
    const int n = m.dof();
    Vector6d e, ed, a_r;
    task_errors(s, r, e, ed, a_r);
    const Vector6d a =
        a_r - kd_ * ed - kp_ * e - model::jacobian_dot_times_velocity(m, data(), s.q, s.qd);
    const double ratio = smallest_ / s0_;
    const double l2 = smallest_ < s0_ ? (1.0 - ratio * ratio) * l_max_ * l_max_ : 0.0;
    Eigen::VectorXd qdd;
    if (n <= 6) {
      const Eigen::MatrixXd jtj = j_.transpose() * j_ + l2 * Eigen::MatrixXd::Identity(n, n);
      qdd = jtj.ldlt().solve(j_.transpose() * a);
    } else {
      const Eigen::MatrixXd jjt = j_ * j_.transpose() + l2 * Eigen::MatrixXd::Identity(6, 6);
      const Eigen::MatrixXd pinv =
          j_.transpose() * jjt.ldlt().solve(Eigen::MatrixXd::Identity(6, 6));
      qdd = pinv * a + (Eigen::MatrixXd::Identity(n, n) - pinv * j_) * (-kn_ * s.qd);
    }
    return model::inverse_dynamics(m, data(), s.q, s.qd, qdd);
  }

  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    Vector6d e, ed, a_r;
    task_errors(s, r, e, ed, a_r);
    LyapunovReport out;
    out.equation = "eq. 30-32 with h = g: V = 1/2 |J q' - w_r'|^2 + 1/2 kp |e_w|^2";
    out.unit = "task units^2/s^2";
    out.value = 0.5 * ed.squaredNorm() + 0.5 * kp_ * e.squaredNorm();
    out.derivative = -kd_ * ed.squaredNorm();
    const int n = context().model.dof();
    if (n != 6) {
      out.reason = fmt::format(
          "no certificate: g is not a diffeomorphism of a {}-joint arm onto "
          "the 6-D pose (least squares{})",
          n, n > 6 ? " plus null-space damping" : "");
    } else if (smallest_ < s0_) {
      out.reason = fmt::format(
          "no certificate near a kinematic singularity: smallest singular "
          "value of J {:.3g} < {:.3g}, damped least squares active",
          smallest_, s0_);
    } else if (mismatch_) {
      out.reason =
          "no certificate: the linearisation is exact only with the robot's model; " + *mismatch_;
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  double kp_ = 0.0, kd_ = 0.0, s0_ = 0.0, l_max_ = 0.0, kn_ = 0.0;
  double smallest_ = 0.0;
  Eigen::MatrixXd j_;
  std::optional<std::string> mismatch_;
};

}  // namespace

std::unique_ptr<ControlLaw> make_resolved_acceleration() {
  return std::make_unique<ResolvedAcceleration>();
}

}  // namespace arm::controller::detail
