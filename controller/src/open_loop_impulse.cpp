// Open-loop impulse control, Koditschek (1987), sec. 2.1.2, kept to show how model error grows
// without feedback.
//
//   u = u_start + u_stop,  u_start = M-hat (v - x20) delta_0(t),  u_stop = -M-hat v delta_t*(t)
//
// Koditschek (1987) moves at unit speed (v = 1) towards theta_d > x10 and stops at t* = theta_d -
// x10. Here v = cruise_speed * sign(q_d - q0) per joint and t* = |q_d - q0| / cruise_speed. An
// ideal impulse cannot be commanded through a zero-order hold: each one is delivered as a single
// control period of torque M-hat dv / dt (the same area M-hat dv). The stop period is chosen so
// that the displacement of the two finite pulses (q0' dt/2 + v dt/2 and v dt/2) plus the cruise
// equals q_d - q0 with the exact model: the stop pulse starts at step k = round((q_d - q0 -
// q0' dt / 2) / (v dt)), k >= 1, counted from activation. The residual is at most v dt / 2.
//
// With M-hat != M Koditschek (1987)'s result follows (sec. 2.1.2): after the stop pulse the arm
// moves at (1 - M-hat/M) x20 forever, so the position error grows linearly in time (and is offset
// by (M-hat/M - 1) v t* already at t*). The law ignores the state after activation: it is open
// loop. Memory: activation time, initial state and target (re-activating restarts the plan).
//
// The law needs the LTI arm of sec. 2.1 (M q'' = tau, constant M, no gravity): configure()
// refuses any other robot with the reason. With a constant, possibly coupled M the vector
// impulse M-hat dv moves every joint independently. With context.torque_limit given, a cruise
// speed whose stop impulse exceeds a joint's limit is refused (Koditschek (1987)'s ideal actuator
// has no limit; a real one turns the impulse into a saturated, longer and weaker push).
//
// No Lyapunov function exists for an open loop: the report gives V = 1/2 |q - q_d|^2 [rad^2]
// (not certified) so that its growth under model error shows.
#include <fmt/format.h>

#include <cmath>

#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

class OpenLoopImpulse final : public ControlLaw {
 public:
  std::string name() const override { return "open_loop_impulse"; }
  std::string description() const override {
    return "open-loop impulse control (start and stop impulses, model M-hat)";
  }
  std::string equation() const override { return "sec. 2.1.2"; }
  bool has_memory() const override { return true; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"cruise_speed", "rad/s", ParameterShape::kScalar, 0.0, 100.0, true, 1.0,
             "speed between the two impulses (Koditschek (1987)'s unit speed)"}};
  }

 protected:
  ConfigureResult on_configure() override {
    if (auto why = not_lti_reason(context().model, data())) {
      return {false, fmt::format("law 'open_loop_impulse' needs the LTI arm M q'' = tau of sec. "
                                 "2.1 (constant M, no gravity): {}",
                                 *why)};
    }
    cruise_ = parameters().scalar("cruise_speed");
    const int n = context().model.dof();
    m_hat_ = model::mass_matrix(context().model, data(), Eigen::VectorXd::Zero(n));
    // The stop impulse, M-hat v / dt with v = cruise_speed on every joint at worst, is known
    // now; it must fit the torque limit (the start impulse depends on the state at activation).
    const Eigen::VectorXd& limit = context().torque_limit;
    if (limit.size() == n) {
      const Eigen::VectorXd stop =
          (m_hat_.cwiseAbs() * Eigen::VectorXd::Constant(n, cruise_)) / context().dt;
      for (int i = 0; i < n; ++i) {
        if (stop[i] > limit[i]) {
          return {false, fmt::format("parameter 'cruise_speed' = {} rad/s needs a stop impulse of "
                                     "{:.4g} N m over one {} s period on joint {}, above its "
                                     "torque limit {:.4g} N m",
                                     cruise_, stop[i], context().dt, i, limit[i])};
        }
      }
    }
    return {};
  }
  void on_activate(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const double dt = context().dt;
    t0_ = s.time;
    target_ = r.q;
    start_dv_ = -s.qd;
    speed_ = Eigen::VectorXd::Zero(n);
    stop_step_ = Eigen::VectorXi::Ones(n);
    for (int i = 0; i < n; ++i) {
      const double d = r.q[i] - s.q[i];
      if (d == 0.0) continue;  // at the target: the start pulse only stops the joint
      speed_[i] = std::copysign(cruise_, d);
      start_dv_[i] += speed_[i];
      const double k = std::round((d - 0.5 * s.qd[i] * dt) / (speed_[i] * dt));
      stop_step_[i] = static_cast<int>(std::max(1.0, std::min(k, 1e9)));
    }
  }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& /*r*/) override {
    const int n = context().model.dof();
    const double dt = context().dt;
    const double step = std::round((s.time - t0_) / dt);
    Eigen::VectorXd dv = Eigen::VectorXd::Zero(n);
    if (step == 0.0) dv += start_dv_;
    for (int i = 0; i < n; ++i) {
      if (step == static_cast<double>(stop_step_[i])) dv[i] -= speed_[i];
    }
    return m_hat_ * dv / dt;
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& /*r*/) override {
    LyapunovReport out;
    out.equation = "sec. 2.1.2 (no Lyapunov function: V = 1/2 |q - q_d|^2 shows the error)";
    out.unit = "rad^2";
    out.value = 0.5 * (s.q - target_).squaredNorm();
    out.reason =
        "open loop: no feedback, so no Lyapunov function; any error in M-hat or in "
        "the initial state grows linearly in time";
    return out;
  }

 private:
  double cruise_ = 1.0;
  Eigen::MatrixXd m_hat_;
  double t0_ = 0.0;
  Eigen::VectorXd target_, start_dv_, speed_;
  Eigen::VectorXi stop_step_;
};

}  // namespace

std::unique_ptr<ControlLaw> make_open_loop_impulse() { return std::make_unique<OpenLoopImpulse>(); }

}  // namespace arm::controller::detail
