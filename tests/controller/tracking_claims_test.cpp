// Koditschek (1987)'s claims about the 1-DOF arm of sec. 2 (M th'' = tau, M constant, gravity
// along the joint axis: the shipped pendulum_1dof), each with a measured figure, on the
// in-process rigid-body plant (rigid_plant_options): high-gain PD tracking (sec. 2.3.2), inverse
// dynamics (sec. 2.3.3) and pole placement (eq. 10).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <iostream>
#include <utility>

#include "../model/test_support.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/parameters.hpp"
#include "closed_loop.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using testing::rigid_plant_options;
using testing::run_closed_loop;

double pendulum_inertia(const model::RobotDescription& robot) {
  model::Data d(robot.model);
  return model::mass_matrix(robot.model, d, Eigen::VectorXd::Zero(1))(0, 0);
}

std::unique_ptr<ControlLaw> configured(const std::string& law, const model::Model& controller,
                                       const model::Model& robot, const ParameterValues& v,
                                       double dt) {
  auto l = default_registry().create(law);
  ControlContext c;
  c.model = controller;
  c.robot_model = robot;
  c.dt = dt;
  const ConfigureResult r = l->configure(c, v);
  EXPECT_TRUE(r.ok) << r.reason;
  return l;
}

// A ramp q_r = rate t (with its derivatives, which pd_tracking does not read).
testing::ReferenceAt ramp(double rate) {
  return [rate](double t) {
    return Reference{Eigen::VectorXd::Constant(1, rate * t),
                     Eigen::VectorXd::Constant(1, rate),
                     Eigen::VectorXd::Zero(1),
                     {},
                     {}};
  };
}

// Sec. 2.3.2: the PD of eq. 3 with the pre-compensation w^2 th_d only (pd_tracking, eq. 27 on
// one joint: kp = M w^2, kd = 2 zeta w M) follows a ramp th_d = th_d' t with the steady error
// th - th_d = -2 zeta th_d' / w (the first term of the text's e(t)), which falls as 1/w: high
// gain. The text prints +2 th_d' zeta / w for e = x - x_d; the arm lags a rising ramp, so the
// sign is minus (a sign lost in the scan). Measured for w = 5, 10, 20 rad/s, zeta = 0.7, th_d' =
// 0.5 rad/s: the error over the last second of 10 s is -0.14, -0.07, -0.035 rad. Tolerance 1e-9
// rad: at the steady state q' = th_d' and q'' = 0, the held torque is 0 and the plant's step is
// exact, so the discrete loop has the continuous steady error; the transient exp(-zeta w t) is
// below 1e-15 after 9 s for w >= 5. The same ramp under inverse_dynamics_pd (sec. 2.3.3, feedback
// on q_r' - q' and the feed-forward) is followed with no steady error (|e| < 1e-9 rad): the
// contrast shows the 2 zeta th_d' / w is the missing velocity reference, not the plant. Negative
// control, checked by hand once: with pd_tracking's damping acting on q_r' - q' (reading the
// reference velocity) the steady error is 0 and the test fails.
TEST(HighGainTracking, SteadyErrorOnARampIsTwoZetaRateOverOmega) {
  const model::RobotDescription robot = load_shipped("pendulum_1dof");
  const double m = pendulum_inertia(robot);
  const double rate = 0.5, zeta = 0.7;
  for (const double w : {5.0, 10.0, 20.0}) {
    const ParameterValues gains{{"kp", {m * w * w}}, {"kd", {2.0 * zeta * w * m}}};
    for (const char* name : {"pd_tracking", "inverse_dynamics_pd"}) {
      auto law = configured(name, robot.model, robot.model, gains, rigid_plant_options().dt);
      plant::Plant plant(robot, rigid_plant_options());
      plant.set_state(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
      const auto trace = run_closed_loop(plant, *law, ramp(rate), 10.0);
      double lo = 1e9, hi = -1e9;
      for (std::size_t k = 0; k < trace.t.size(); ++k) {
        if (trace.t[k] < 9.0) continue;
        lo = std::min(lo, trace.error[k][0]);
        hi = std::max(hi, trace.error[k][0]);
      }
      const double expected = std::string(name) == "pd_tracking" ? -2.0 * zeta * rate / w : 0.0;
      std::cout << name << ", w = " << w << " rad/s: steady error in [" << lo << ", " << hi
                << "] rad (sec. 2.3.2: " << -2.0 * zeta * rate / w << ")\n";
      EXPECT_NEAR(lo, expected, 1e-9) << name << ", w = " << w;
      EXPECT_NEAR(hi, expected, 1e-9) << name << ", w = " << w;
    }
  }
}

// A sum of two sines (0.4 rad at 1.3 rad/s, 0.15 rad at 4.1 rad/s) with its derivatives.
Reference two_sines(double t) {
  const double a1 = 0.4, w1 = 1.3, a2 = 0.15, w2 = 4.1;
  return {Eigen::VectorXd::Constant(1, a1 * std::sin(w1 * t) + a2 * std::sin(w2 * t)),
          Eigen::VectorXd::Constant(1, a1 * w1 * std::cos(w1 * t) + a2 * w2 * std::cos(w2 * t)),
          Eigen::VectorXd::Constant(
              1, -a1 * w1 * w1 * std::sin(w1 * t) - a2 * w2 * w2 * std::sin(w2 * t)),
          {},
          {}};
}

// Sec. 2.3.3: with M exactly known, the inverse-dynamics pre-compensation tracks any reference
// exactly (e(t) is the initial condition's decay alone); "any uncertainty in the model ... will
// invalidate the result". Started on the reference, the only error left on the plant is the
// sampled loop's: the semi-implicit step adds (dt/2) q'' to the position's rate, which the error
// loop passes with G(s) = (s + 2 zeta w) / (s^2 + 2 zeta w s + w^2), so |e| <= sum_i |G(j w_i)|
// (dt/2) a_i w_i^2 = 2.3e-4 rad (measured 2.1e-4 rad at dt = 1 ms over 2..6 s; asserted below
// 1.2 x the prediction), first order in dt (ratio at dt / 2 in [0.4, 0.6]; measured 0.500), so
// it is the discretisation's, not the law's. With M-hat = 1.1 M the loop is
// e'' + 2 zeta w e' + w^2 e = 0.1 q_r'', so |e| <= sum_i 0.1 a_i w_i^2 / |w^2 - w_i^2 +
// 2 j zeta w w_i| = 3.17e-3 rad (measured 3.19e-3; asserted within [0.8, 1.2] of it: the sines
// reach their joint peak only approximately in 4 s, and the integrator's 2e-4 adds). Gains
// w = 10 rad/s, zeta = 0.7. Negative control, checked by hand once: without the feed-forward
// (the law's inverse_dynamics term removed) the error is 3.0e-2 rad, the same at dt / 2, and
// the test fails.
TEST(InverseDynamics, TracksExactlyWithTheExactModelAndNotWithAWrongOne) {
  const model::RobotDescription robot = load_shipped("pendulum_1dof");
  const double m = pendulum_inertia(robot);
  const double w = 10.0, zeta = 0.7;
  const ParameterValues gains{{"kp", {m * w * w}}, {"kd", {2.0 * zeta * w * m}}};
  const auto run = [&](double ratio, double dt) {
    const model::Model m_hat =
        model::with_parameters(robot.model, ratio * model::parameters(robot.model));
    plant::PlantOptions options = rigid_plant_options();
    options.dt = dt;
    auto law = configured("inverse_dynamics_pd", m_hat, robot.model, gains, dt);
    plant::Plant plant(robot, options);
    plant.set_state(two_sines(0.0).q, two_sines(0.0).qd);
    return run_closed_loop(plant, *law, two_sines, 6.0).max_error_after(2.0);
  };
  const double exact = run(1.0, 1e-3);
  const double half = run(1.0, 5e-4);
  const double wrong = run(1.1, 1e-3);
  std::cout << "inverse dynamics on the pendulum: max |e| after 2 s = " << exact
            << " rad (dt = 1 ms), " << half << " rad (0.5 ms, ratio " << half / exact
            << "); with M-hat = 1.1 M: " << wrong << " rad\n";
  double integrator = 0.0, model_error = 0.0;
  for (const auto& [a, f] : {std::pair{0.4, 1.3}, std::pair{0.15, 4.1}}) {
    const std::complex<double> s(0.0, f);
    const std::complex<double> loop = s * s + 2.0 * zeta * w * s + w * w;
    integrator += std::abs((s + 2.0 * zeta * w) / loop) * 0.5e-3 * a * f * f;
    model_error += 0.1 * a * f * f / std::abs(loop);
  }
  std::cout << "  predicted: integrator " << integrator << " rad, 10 % model error " << model_error
            << " rad\n";
  EXPECT_LT(exact, 1.2 * integrator);
  EXPECT_GT(half / exact, 0.4);
  EXPECT_LT(half / exact, 0.6);
  EXPECT_GT(wrong, 0.8 * model_error);
  EXPECT_LT(wrong, 1.2 * model_error);
}

// Eq. 10: pole placement, tau = -M-hat (k1 e + k2 q'), places the closed loop's poles at
// -(k2 +- sqrt(k2^2 - 4 k1)) / 2: here k1 = 100 /s^2, k2 = 4 /s, poles -2 +- 9.798j /s. They are
// measured from the response to an initial error of 0.5 rad (5 s): the sampled error of a
// second-order linear loop obeys e_{k+2} = a e_{k+1} + b e_k exactly, so a, b are fitted by
// least squares over the trace, the discrete poles z are the roots of z^2 - a z - b and the
// measured poles s = ln(z) / dt. Tolerances: the fit's residual is below 1e-12 of the error's
// size (the loop is linear: this checks that the plant is the LTI arm); a measured pole lies
// within |s| dt (relative) of the placed one s: the zero-order hold and the semi-implicit step
// shift poles by O(|s| dt) (measured 0.10 |s| dt for the complex pair, 0.62 |s| dt for both
// real poles: 1.0e-3, 1.2e-3 and 1.1e-2 relative). A second set,
// k1 = 36, k2 = 20 (real poles -2 and -18), checks the overdamped case. Negative control,
// checked by hand once: without M-hat (tau = -(k1 e + k2 q')) the gains act as k1 / M, k2 / M
// (M = 2.3e-4 kg m^2 here), the sampled loop diverges and the test fails.
TEST(PolePlacement, MeasuredPolesOfTheClosedLoopAreThePlacedOnes) {
  const model::RobotDescription robot = load_shipped("pendulum_1dof");
  struct Case {
    double k1, k2;
  };
  for (const Case& c : {Case{100.0, 4.0}, Case{36.0, 20.0}}) {
    const double dt = rigid_plant_options().dt;
    auto law = configured("pole_placement", robot.model, robot.model,
                          {{"k1", {c.k1}}, {"k2", {c.k2}}}, dt);
    plant::Plant plant(robot, rigid_plant_options());
    plant.set_state(Eigen::VectorXd::Constant(1, 0.5), Eigen::VectorXd::Zero(1));
    const auto trace =
        run_closed_loop(plant, *law, testing::set_point(Eigen::VectorXd::Zero(1)), 5.0);
    const auto rows = static_cast<Eigen::Index>(trace.t.size()) - 2;
    Eigen::MatrixXd x(rows, 2);
    Eigen::VectorXd y(rows);
    for (Eigen::Index k = 0; k < rows; ++k) {
      const auto i = static_cast<std::size_t>(k);
      x(k, 0) = trace.error[i + 1][0];
      x(k, 1) = trace.error[i][0];
      y[k] = trace.error[i + 2][0];
    }
    const Eigen::Vector2d ab = x.colPivHouseholderQr().solve(y);
    const double residual = (x * ab - y).cwiseAbs().maxCoeff();
    const std::complex<double> disc = std::sqrt(std::complex<double>(ab[0] * ab[0] + 4.0 * ab[1]));
    const std::complex<double> placed_disc =
        std::sqrt(std::complex<double>(c.k2 * c.k2 - 4.0 * c.k1));
    for (const double sign : {1.0, -1.0}) {
      const std::complex<double> z = 0.5 * (ab[0] + sign * disc);
      const std::complex<double> s = std::log(z) / dt;
      // The placed pole with the same sign of the imaginary part (or the same order if real).
      const std::complex<double> placed = 0.5 * (-c.k2 + sign * placed_disc);
      std::cout << "k1 = " << c.k1 << ", k2 = " << c.k2 << ": measured pole " << s << " /s, placed "
                << placed << " /s (relative " << std::abs(s - placed) / std::abs(placed)
                << "); fit residual " << residual << " rad\n";
      EXPECT_LT(std::abs(s - placed), std::abs(placed) * dt * std::abs(placed)) << "k1 = " << c.k1;
    }
    EXPECT_LT(residual, 1e-12 * 0.5);
  }
}

}  // namespace
}  // namespace arm::controller
