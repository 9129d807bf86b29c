// Koditschek (1987)'s failure of adaptive gravity cancellation (sec. 5.3.2, eq. 34), reproduced: on
// the 2-link arm with wrong initial estimates the arm stops at a point that is not the goal, on the
// manifold of equilibria K1 (q - q_d) = k-hat(q) - k(q), at the point predicted without the
// simulation.
//
// The independent prediction. Along eq. 34, p-hat' = -Gamma Y_g(q)^T q' = -Gamma d/dt u(q), where
// U(q) = u(q)^T p is the potential energy (linear in p) and Y_g = du/dq^T, so
//   p-hat(t) = p-hat(0) - Gamma [u(q(t)) - u(q(0))]                       (a function of q alone)
// and the closed loop is a damped mechanical system in the potential
//   W(q) = 1/2 e^T K1 e + U(q) - u(q)^T p-hat(0) + 1/2 |u(q) - u(q0)|^2_Gamma.
// So the arm comes to rest at a local minimum of W; the test finds it by descent on W from q0
// (u(q) - u(q0) as the line integral of Y_g^T dq by Simpson's rule, U and u^T p-hat(0) from
// model::potential_energy), then compares with the simulated end point.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <iostream>

#include "../model/test_support.hpp"
#include "adaptive_fixtures.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using testing::rigid_plant_options;

// u(q1) - u(q0) = integral of Y_g(q)^T dq along the segment (Simpson, `intervals` even).
Eigen::VectorXd potential_regressor_change(const model::Model& m, const Eigen::VectorXd& q0,
                                           const Eigen::VectorXd& q1, int intervals = 64) {
  model::Data d(m);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(q0.size());
  const Eigen::VectorXd dq = q1 - q0;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(10 * m.dof());
  for (int i = 0; i <= intervals; ++i) {
    const double w = (i == 0 || i == intervals) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    const Eigen::VectorXd q = q0 + dq * (static_cast<double>(i) / intervals);
    sum += w * (model::regressor(m, d, q, zero, zero).transpose() * dq);
  }
  return sum / (3.0 * intervals);
}

TEST(AdaptiveGravityPd, TwoLinkWithWrongEstimatesStopsOnTheManifoldNotAtTheGoal) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  const model::Model& m = robot.model;
  // Wrong initial estimates: link 1 at 60 %, link 2 at 40 % of its mass and moments.
  const model::Model guess =
      testing::with_body_scaled(testing::with_body_scaled(m, 0, 0.6), 1, 0.4);
  const double kp = 10.0, kd = 2.0, gamma = 0.1;
  const Eigen::Vector2d q_d(0.6, 0.4), q0(0.0, 0.0);

  ControlContext c;
  c.model = guess;
  c.robot_model = m;
  c.dt = rigid_plant_options().dt;
  const auto law = default_registry().create("adaptive_gravity_pd");
  ASSERT_TRUE(law->configure(c, {{"kp", {kp}}, {"kd", {kd}}, {"gamma", {gamma}}}).ok);
  plant::Plant plant(robot, rigid_plant_options());
  plant.set_state(q0, Eigen::Vector2d::Zero());
  const testing::AdaptiveTrace tr =
      testing::run_adaptive(plant, *law, testing::set_point(q_d), 30.0);
  const Eigen::VectorXd q_end = tr.loop.q.back();
  const Eigen::VectorXd p_end = tr.estimate.back().estimate;
  const double speed_end = tr.loop.max_speed_after(29.0);

  // Koditschek (1987)'s manifold at the end point, with the model library's RNEA gravity (not the
  // regressor the law uses) for k(q).
  model::Data d(m);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(2);
  const Eigen::VectorXd k_true = model::gravity(m, d, q_end);
  const Eigen::VectorXd k_hat = model::regressor(m, d, q_end, zero, zero) * p_end;
  const Eigen::VectorXd manifold_residual = kp * (q_end - q_d) - (k_hat - k_true);

  // The estimate predicted from the end point alone.
  const Eigen::VectorXd p0 = model::parameters(guess);
  const Eigen::VectorXd g = testing::documented_gamma(p0, gamma);
  Eigen::VectorXd p_predicted = p0 - g.cwiseProduct(potential_regressor_change(m, q0, q_end));
  for (Eigen::Index i = 0; i < p0.size(); ++i) {
    if (i % 10 >= 4) p_predicted[i] = p0[i];  // inertias do not enter gravity: never adapted
  }

  // The rest point predicted without the simulation: descent on W from q0.
  model::Data dg(guess);
  const auto w_of = [&](const Eigen::VectorXd& q) {
    const Eigen::VectorXd du = potential_regressor_change(m, q0, q);
    const Eigen::VectorXd e = q - q_d;
    return 0.5 * kp * e.squaredNorm() + model::potential_energy(m, d, q) -
           model::potential_energy(guess, dg, q) + 0.5 * du.cwiseAbs2().dot(g);
  };
  const auto grad_of = [&](const Eigen::VectorXd& q) {
    const Eigen::VectorXd p_hat = p0 - g.cwiseProduct(potential_regressor_change(m, q0, q));
    return Eigen::VectorXd(kp * (q - q_d) + model::gravity(m, d, q) -
                           model::regressor(m, d, q, zero, zero) * p_hat);
  };
  Eigen::VectorXd q_star = q0;
  double step = 0.05;
  for (int it = 0; it < 2000; ++it) {
    const Eigen::VectorXd grad = grad_of(q_star);
    if (grad.norm() < 1e-10) break;
    const double w0 = w_of(q_star);
    while (step > 1e-12 && w_of(q_star - step * grad) > w0 - 0.5 * step * grad.squaredNorm()) {
      step *= 0.5;
    }
    q_star -= step * grad;
    step *= 2.0;
  }
  std::cout << "adaptive_gravity_pd: goal " << q_d.transpose() << ", simulated rest point "
            << q_end.transpose() << " (|q - q_d| = " << (q_end - q_d).norm() << " rad, speed "
            << speed_end << "), predicted rest point " << q_star.transpose() << " (grad W "
            << grad_of(q_star).norm() << "), manifold residual " << manifold_residual.norm()
            << " N m, estimate vs prediction " << (p_end - p_predicted).norm() << " of change "
            << (p_end - p0).norm() << "\n";
  RecordProperty("rest_point", std::to_string(q_end[0]) + " " + std::to_string(q_end[1]));
  // At rest (measured 6e-15 rad/s over the last second).
  EXPECT_LT(speed_end, 1e-6);
  // Not at the goal: Koditschek (1987)'s failure (measured |q - q_d| = 0.242 rad).
  EXPECT_GT((q_end - q_d).norm(), 0.1);
  // On Koditschek (1987)'s manifold of equilibria (measured 1.3e-14 N m; rounding of two gravity
  // paths).
  EXPECT_LT(manifold_residual.norm(), 1e-8);
  // The stated point, q = (0.3590, 0.3781) rad, the minimum of W found by descent (to 1e-3 rad).
  EXPECT_NEAR(q_star[0], 0.3590, 1e-3);
  EXPECT_NEAR(q_star[1], 0.3781, 1e-3);
  EXPECT_LT(grad_of(q_star).norm(), 1e-8);
  // The simulation stops there: to 5e-4 rad (measured 5e-5 rad; the law steps p-hat by explicit
  // Euler at 1 kHz, so its estimate departs from the exact integral by O(dt) of its change).
  EXPECT_LT((q_end - q_star).norm(), 5e-4);
  // The estimate is the one the end point alone predicts, to 1 % of its change (measured 0.43 %,
  // the same O(dt) departure).
  EXPECT_LT((p_end - p_predicted).norm(), 1e-2 * (p_end - p0).norm());
}

}  // namespace
}  // namespace arm::controller
