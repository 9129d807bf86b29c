// Gradient control over joint space: the task-encoding law of Koditschek (1987), sec. 4.2.2, eqs.
// 21-22.
//
//   tau = k-hat(q) - K2 q' - D_q eps~(q)^T                                     (eqs. 21-22)
//
// with eps~(q) = eps(g(q)) the task objective composed with the kinematics (the objective
// library, task), so D_q eps~^T = Dg(q)^T D_y eps^T for task-space terms.
// Where the code differs from the print: the text states u = k - K2 q' - D eps^T, but eq. 22
// prints the closed loop with + signs (a scan error); with the
// correct dynamics M q'' + B q' + k = tau (eq. 15) only the minus signs make v below decrease.
//
// Lyapunov function (sec. 4.2.2): v = eps~(q) + 1/2 q'^T M(q) q'. Along the closed loop,
//   v' = D eps~ q' + q'^T M q'' + 1/2 q'^T M' q'
//      = q'^T (tau - B q' - k + D eps~^T) + 1/2 q'^T M' q' = -q'^T K2 q'
// by the skew symmetry of M' - 2B (Corollary 3), with exact gravity. LaSalle: the arm comes to
// rest at a critical point of eps~: the goal, or a stall point (a critical point of eps away from
// the goal, or a kinematic singularity where D_y eps^T lies in ker Dg^T), which the node's
// StallDetector reports. An impedance term's task damping D adds -Dg^T D Dg q' to tau and
// -q'^T Dg^T D Dg q' to v'.
//
// A new objective (a new goal, obstacle or weight on the bus) would change tau in one cycle by
// the change of the gradient. The law blends instead: over `blend_time` the gradient term is
// (1 - s) D eps~_old + s D eps~_new with s rising linearly from 0 to 1, so the torque changes by
// at most |D eps~_new - D eps~_old| dt / blend_time per cycle. While it blends, v is
// time-varying (v' gains s' (eps~_new - eps~_old)) and the law reports no certificate.
//
// Sign conventions: q' = joint velocity, K2 = kd symmetric positive definite, tau the joint
// torque on the links (positive along the joint axis).
#include <fmt/format.h>

#include <algorithm>
#include <memory>

#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

using task::Objective;
using task::ObjectiveData;

// One objective with its workspace and the task damping its impedance terms ask for.
struct Held {
  std::shared_ptr<const Objective> objective;
  std::unique_ptr<ObjectiveData> data;
  Eigen::Matrix3d damping = Eigen::Matrix3d::Zero();  // [N s/m] base axes

  void set(const model::Model& model, std::shared_ptr<const Objective> o) {
    objective = std::move(o);
    data.reset();
    damping.setZero();
    if (!objective) return;
    data = std::make_unique<ObjectiveData>(model, *objective);
    for (const task::Term& t : objective->terms) {
      if (t.kind == task::TermKind::kImpedance && t.params.size() >= 6) {
        for (std::size_t i = 0; i < 3; ++i)
          damping(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)) += t.params[3 + i];
      }
    }
  }
  double evaluate(const model::Model& model, const Eigen::VectorXd& q) {
    return task::evaluate(model, *objective, *data, q);
  }
};

class Gradient final : public ControlLaw {
 public:
  std::string name() const override { return "gradient"; }
  std::string description() const override {
    return "gradient control of a task objective with gravity cancellation";
  }
  std::string equation() const override { return "sec. 4.2.2, eqs. 21-22"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kd", "N m s/rad", ParameterShape::kMatrix, 0.0, 1e5, true, 5.0,
             "K2, symmetric positive definite joint damping"},
            {"blend_time", "s", ParameterShape::kScalar, 0.0, 10.0, false, 0.2,
             "time over which a new objective's gradient replaces the old one (0 = at once)"}};
  }
  bool has_memory() const override { return true; }
  const ObjectiveData* objective_evaluation() const override {
    return evaluated_ && current_.data ? current_.data.get() : nullptr;
  }

 protected:
  ConfigureResult on_configure() override {
    k2_ = parameters().matrix("kd");
    blend_time_ = parameters().scalar("blend_time");
    gravity_ = gravity_differs_over_range(context());
    return {};
  }
  void on_robot_model() override { gravity_ = gravity_differs_over_range(context()); }
  void on_activate(const JointState& /*s*/, const Reference& r) override {
    previous_.set(context().model, nullptr);
    current_.set(context().model, r.objective);
    evaluated_ = false;
  }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    follow(s, r);
    const model::Model& m = context().model;
    Eigen::VectorXd tau = model::gravity(m, data(), s.q) - k2_ * s.qd;
    if (!current_.objective) return tau;
    current_.evaluate(m, s.q);
    evaluated_ = true;
    const double w = blend_weight(s.time);
    if (w < 1.0) {
      previous_.evaluate(m, s.q);
      tau -= w * current_.data->gradient + (1.0 - w) * previous_.data->gradient;
    } else {
      tau -= current_.data->gradient;
    }
    const Eigen::MatrixXd& j = current_.data->tool_jacobian;
    if (!current_.damping.isZero()) tau -= j.transpose() * (current_.damping * (j * s.qd));
    return tau;
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    follow(s, r);
    const model::Model& m = context().model;
    LyapunovReport out;
    out.equation = "sec. 4.2.2: V = eps~(q) + 1/2 q'^T M q', " + inertia_used(context());
    model::Data& arm_data = context().robot_model ? robot_data() : data();
    const double kinetic =
        0.5 * s.qd.dot(model::mass_matrix(arm_model(context()), arm_data, s.q) * s.qd);
    if (!current_.objective) {
      out.value = kinetic;
      out.derivative = -s.qd.dot(k2_ * s.qd);
      out.reason = "no task objective received (publish one on ARM_OBJECTIVE): the law only damps";
      return out;
    }
    const double eps = current_.evaluate(m, s.q);
    evaluated_ = true;
    const Eigen::MatrixXd& j = current_.data->tool_jacobian;
    const Eigen::VectorXd v = j * s.qd;
    double vdot = -s.qd.dot(k2_ * s.qd) - v.dot(current_.damping * v);
    const double w = blend_weight(s.time);
    if (w < 1.0) {
      const double eps_old = previous_.evaluate(m, s.q);
      out.value = w * eps + (1.0 - w) * eps_old + kinetic;
      vdot += (eps - eps_old) / blend_time_;
      out.derivative = vdot;
      out.reason = fmt::format(
          "blending to objective {} v{} ({:.0f} % done): V is time-varying until the blend ends",
          current_.objective->id, current_.objective->version, 100.0 * w);
      return out;
    }
    out.value = eps + kinetic;
    out.derivative = vdot;
    if (gravity_) {
      out.reason = *gravity_;
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  // A new objective (by pointer) starts a blend from the one held.
  void follow(const JointState& s, const Reference& r) {
    if (r.objective == current_.objective) return;
    if (current_.objective && r.objective && blend_time_ > 0.0) {
      std::swap(previous_, current_);
      blend_start_ = s.time;
    } else {
      previous_.set(context().model, nullptr);
    }
    current_.set(context().model, r.objective);
    evaluated_ = false;
  }
  // s in [0, 1]: the new objective's share of the gradient term.
  double blend_weight(double time) {
    if (!previous_.objective) return 1.0;
    const double w = (time - blend_start_) / blend_time_;
    if (w >= 1.0) {
      previous_.set(context().model, nullptr);
      return 1.0;
    }
    return std::clamp(w, 0.0, 1.0);
  }

  Eigen::MatrixXd k2_;
  std::optional<std::string> gravity_;  // k-hat != k somewhere in the joint range
  double blend_time_ = 0.0;
  Held current_, previous_;
  double blend_start_ = 0.0;
  bool evaluated_ = false;
};

}  // namespace

std::unique_ptr<ControlLaw> make_gradient() { return std::make_unique<Gradient>(); }

}  // namespace arm::controller::detail
