// Task encoding, Koditschek (1987), sec. 4.1.2: the fall lines of the curve-shaping objective
// follow the curve, and the gradient law of sec. 4.2.2 with an impedance term (Hogan) adds the
// task damping D (tau gains -Dg^T D Dg q'), both measured.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <iostream>
#include <memory>

#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/kinematics.hpp"
#include "arm/model/loaders.hpp"
#include "arm/task/objective.hpp"
#include "closed_loop.hpp"
#include "objective_fixtures.hpp"

namespace arm::controller {
namespace {

using testing::rigid_plant_options;
using testing::run_closed_loop;

// A Cartesian arm with skewed prismatic axes (joint 1 along x, joint 2 in the x-y plane at 60
// degrees from x, joint 3 in the x-z plane at 17.5 degrees from z), unit masses, no gravity: the
// tool point is y = A q with a constant, non-orthogonal Jacobian A, and M is constant, so the
// gradient law's closed loop is linear, and a damping applied in joint space instead of through
// Dg^T D Dg gives a different loop.
model::RobotDescription skewed_cartesian_arm() {
  const std::string link = R"(<inertial><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>)";
  const std::string limit = R"(<limit lower="-10" upper="10" velocity="10" effort="100"/>)";
  const std::string xml = R"(<?xml version="1.0"?><robot name="skewed_cartesian">
    <link name="base"/>
    <joint name="j1" type="prismatic"><parent link="base"/><child link="l1"/>
      <axis xyz="1 0 0"/>)" +
                          limit + R"(</joint>
    <link name="l1">)" + link +
                          R"(</link>
    <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
      <axis xyz="0.5 0.8660254037844386 0"/>)" +
                          limit + R"(</joint>
    <link name="l2">)" + link +
                          R"(</link>
    <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
      <axis xyz="0.3 0 0.9539392014169456"/>)" +
                          limit + R"(</joint>
    <link name="l3">)" + link +
                          R"(</link></robot>)";
  model::RobotDescription robot;
  robot.model = model::load_urdf_string(xml, "", "skewed_cartesian");
  robot.model.gravity.setZero();
  for (const char* j : {"j1", "j2", "j3"}) {
    model::ActuatorSpec a;
    a.joint = j;
    robot.actuators.push_back(a);
  }
  return robot;
}

// c2(z) = 0.8 z + 1.5 z^2, c3(z) = -0.6 z + 0.5 z^2 (params: coefficients of z, z^2).
constexpr double kC2[] = {0.8, 1.5}, kC3[] = {-0.6, 0.5};

task::Objective curve_objective(double alpha) {
  task::Objective o;
  o.id = 1;
  o.goal_kind = task::GoalKind::kTaskPosition;
  o.goal_position = Eigen::Vector3d(0.4, -0.1, 0.3);  // [m] w_d = c(0)
  // alpha2 = alpha3 = alpha, the curve frame = the base frame, m = 2 coefficients per polynomial.
  o.terms.push_back({task::TermKind::kCurveTrace,
                     task::Space::kTask,
                     "curve",
                     1.0,
                     {alpha, alpha, 1.0, 0.0, 0.0, 0.0, 2.0, kC2[0], kC2[1], kC3[0], kC3[1]}});
  return o;
}

struct FallLine {
  double worst_offset_error = 0.0;  ///< max |s - s_pred| / max |s_pred| after the transient
  double largest_offset = 0.0;      ///< max |s| after the transient [m]
  double final_distance = 0.0;      ///< |w(T)| [m]
};

// Sec. 4.1.2: eps = w1^2 + alpha [(w2 - c2(w1))^2 + (w3 - c3(w1))^2] (w = y - w_d). Its fall
// line w' = -D_w eps^T, integrated by RK4 from w0 (step 0.1 / alpha, 8 s), with s = (w2 - c2,
// w3 - c3) the offset from the curve measured along w2, w3. Along the fall line
// s' = -2 alpha s + c' w1' ... gives, once the fast part exp(-2 alpha t) has died, the slow
// manifold s = w1 c'(w1) / (alpha (1 + |c'(w1)|^2)) + O(1 / alpha^2), c' = (c2', c3'): the fall
// line hugs the curve at a distance that falls as 1 / alpha. The gradient is the objective
// library's (task::evaluate_point), not written out here.
FallLine fall_line(double alpha, const Eigen::Vector3d& w0) {
  task::Objective o = curve_objective(alpha);
  const model::Model arm = skewed_cartesian_arm().model;
  o.tool = task::tool_point(arm, "", Eigen::Vector3d::Zero());
  task::validate(o, arm);
  const auto gradient = [&](const Eigen::Vector3d& w) {
    Eigen::Vector3d g;
    task::evaluate_point(o, o.goal_position + w, g);
    return Eigen::Vector3d(-g);
  };
  const auto poly = [](const double* a, double z, double& v, double& d) {
    v = a[0] * z + a[1] * z * z;
    d = a[0] + 2.0 * a[1] * z;
  };
  FallLine out;
  const double h = 0.1 / alpha, settle = 10.0 / alpha, duration = 8.0;
  Eigen::Vector3d w = w0;
  double largest_pred = 0.0, worst = 0.0;
  for (double t = 0.0; t < duration; t += h) {
    if (t >= settle) {
      double c2, d2, c3, d3;
      poly(kC2, w[0], c2, d2);
      poly(kC3, w[0], c3, d3);
      const Eigen::Vector2d s(w[1] - c2, w[2] - c3);
      const Eigen::Vector2d c(d2, d3);
      const Eigen::Vector2d pred = w[0] * c / (alpha * (1.0 + c.squaredNorm()));
      largest_pred = std::max(largest_pred, pred.norm());
      worst = std::max(worst, (s - pred).norm());
      out.largest_offset = std::max(out.largest_offset, s.norm());
    }
    const Eigen::Vector3d k1 = gradient(w);
    const Eigen::Vector3d k2 = gradient(w + 0.5 * h * k1);
    const Eigen::Vector3d k3 = gradient(w + 0.5 * h * k2);
    const Eigen::Vector3d k4 = gradient(w + h * k3);
    w += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  out.worst_offset_error = worst / largest_pred;
  out.final_distance = w.norm();
  return out;
}

// Tolerances: the measured offset from the curve agrees with the slow-manifold prediction to
// within 1 / alpha relative (the neglected O(1 / alpha^2) over the O(1 / alpha) prediction;
// measured 0.20 / alpha .. 0.29 / alpha) for alpha = 30, 300, 3000 from three starts off the
// curve (0.17 .. 0.22 m), checked after the fast part has decayed (t >= 10 / alpha); the largest
// offset at alpha = 3000 is below 1/50 of that at alpha = 30 (measured 7.6e-4 m and 1.04e-5 m:
// 73x; 100x is the 1 / alpha law, less because the window at alpha = 30 opens earlier, at a
// larger w1); the fall line ends at the goal (|w(8 s)| < 1e-4 m, measured <= 3.5e-5 m: w1 decays
// at 2 / (1 + |c'|^2) near the goal). Negative control, checked by hand once: with the chain-rule
// term -alpha2 e2 c2' - alpha3 e3 c3' dropped from curve_trace's dw[0] (a field that is not
// eps's gradient) the offset misses the prediction by 0.7 .. 2 relative (|c'|^2) and the test
// fails.
TEST(CurveShaping, FallLinesHugTheCurveCloserAsAlphaGrows) {
  double first = 0.0;
  for (const double alpha : {30.0, 300.0, 3000.0}) {
    double largest = 0.0;
    for (const Eigen::Vector3d& w0 :
         {Eigen::Vector3d(0.2, 0.0, 0.1), Eigen::Vector3d(-0.15, 0.1, -0.05),
          Eigen::Vector3d(0.1, -0.1, 0.1)}) {
      const FallLine f = fall_line(alpha, w0);
      std::cout << "alpha " << alpha << ", w0 " << w0.transpose() << ": offset error x alpha "
                << f.worst_offset_error * alpha << ", largest offset " << f.largest_offset
                << " m, |w(T)| " << f.final_distance << " m\n";
      EXPECT_LT(f.worst_offset_error, 1.0 / alpha) << "alpha " << alpha;
      EXPECT_LT(f.final_distance, 1e-4) << "alpha " << alpha;
      largest = std::max(largest, f.largest_offset);
    }
    if (alpha == 30.0) first = largest;
    if (alpha == 3000.0) {
      EXPECT_LT(largest, first / 50.0);
    }
  }
}

// The gradient law with an impedance term eps = 1/2 (y - y_d)^T K (y - y_d) and task damping D:
// the closed loop is M q'' + (K2 + A^T D A) q' + A^T K A (q - q_d) = 0, linear, whose poles are
// the eigenvalues of [[0, I], [-M^-1 A^T K A, -M^-1 (K2 + A^T D A)]]. Measured: the plant's
// sampled state x = (q, q') obeys x_{k+1} = Phi x_k; Phi is fitted by least squares from 3 s of
// the response to an initial offset, and its eigenvalues z give the poles s = ln(z) / dt.
// K = (40, 60, 90) N/m, D = (12, 3, 20) N s/m, K2 = 0.5 N s/m. The plant steps semi-implicit
// Euler with the torque held, so Phi can also be predicted exactly from the continuous loop.
// Tolerances: the fit's residual below 1e-10 of the state's size (measured 6e-16: a linear loop);
// the fitted Phi equals the predicted one to 1e-9 (measured 3e-15, rounding), and differs by
// more than 1e-3 from the Phi of the same loop with D applied in joint space (K2 + D instead of
// K2 + A^T D A; measured 3.5e-3) and without D (measured 2.0e-2), so the check tells the task
// damping from those; each measured continuous pole ln(z) / dt lies within 2 |s|^2 dt of a pole
// of the continuous loop (the hold and the semi-implicit step shift poles by O(|s| dt)
// relative; measured 0.08 .. 1.39 |s|^2 dt). Negative control, checked by hand once: with the
// law's damping term written -D q' (joint space) the fitted Phi is the joint-space one (to
// 6e-15) and the test fails.
TEST(ImpedanceTerm, TaskDampingGivesThePredictedClosedLoopPoles) {
  const model::RobotDescription robot = skewed_cartesian_arm();
  const model::Model& m = robot.model;
  const double dt = rigid_plant_options().dt;
  const Eigen::Vector3d k(40.0, 60.0, 90.0), damping(12.0, 3.0, 20.0);
  const double k2 = 0.5;
  model::Data d(m);
  const Eigen::Vector3d q_goal(0.1, -0.2, 0.15);
  auto objective = std::make_shared<task::Objective>();
  objective->id = 1;
  objective->goal_kind = task::GoalKind::kTaskPosition;
  objective->goal_position = model::end_effector_pose(m, d, q_goal).translation();
  objective->tool = task::tool_point(m, "", Eigen::Vector3d::Zero());
  objective->terms.push_back({task::TermKind::kImpedance,
                              task::Space::kTask,
                              "impedance",
                              1.0,
                              {k[0], k[1], k[2], damping[0], damping[1], damping[2]}});
  auto law = default_registry().create("gradient");
  ControlContext c;
  c.model = m;
  c.robot_model = m;
  c.dt = dt;
  ASSERT_TRUE(law->configure(c, {{"kd", {k2}}, {"blend_time", {0.0}}}).ok);
  plant::Plant plant(robot, rigid_plant_options());
  plant.set_state(q_goal + Eigen::Vector3d(0.05, -0.04, 0.03), Eigen::Vector3d(0.1, 0.2, -0.1));
  const auto trace = run_closed_loop(plant, *law, testing::with_objective(q_goal, objective), 3.0);
  // Fit Phi: X1 = Phi X0 over the samples, x = (q - q_goal, q').
  const auto samples = static_cast<Eigen::Index>(trace.t.size());
  Eigen::MatrixXd x0(samples - 1, 6), x1(samples - 1, 6);
  for (Eigen::Index i = 0; i + 1 < samples; ++i) {
    const auto a = static_cast<std::size_t>(i);
    x0.row(i) << (trace.q[a] - q_goal).transpose(), trace.qd[a].transpose();
    x1.row(i) << (trace.q[a + 1] - q_goal).transpose(), trace.qd[a + 1].transpose();
  }
  const Eigen::MatrixXd phi_t = x0.colPivHouseholderQr().solve(x1);
  const double residual = (x0 * phi_t - x1).cwiseAbs().maxCoeff() / x0.cwiseAbs().maxCoeff();
  Eigen::VectorXcd measured = Eigen::EigenSolver<Eigen::MatrixXd>(phi_t.transpose()).eigenvalues();
  for (Eigen::Index i = 0; i < measured.size(); ++i) measured[i] = std::log(measured[i]) / dt;
  // Predicted poles for a joint damping matrix c_q.
  const Eigen::Matrix3d jac = model::end_effector_jacobian(m, d, q_goal).topRows<3>();
  const Eigen::Matrix3d mass = model::mass_matrix(m, d, q_goal);
  const auto poles = [&](const Eigen::Matrix3d& c_q) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(6, 6);
    a.topRightCorner<3, 3>().setIdentity();
    a.bottomLeftCorner<3, 3>() = -mass.inverse() * jac.transpose() * k.asDiagonal() * jac;
    a.bottomRightCorner<3, 3>() = -mass.inverse() * c_q;
    return Eigen::VectorXcd(Eigen::EigenSolver<Eigen::MatrixXd>(a).eigenvalues());
  };
  const Eigen::Matrix3d k2_i = k2 * Eigen::Matrix3d::Identity();
  const Eigen::VectorXcd task = poles(k2_i + jac.transpose() * damping.asDiagonal() * jac);
  const Eigen::VectorXcd joint = poles(k2_i + Eigen::Matrix3d(damping.asDiagonal()));
  const Eigen::VectorXcd undamped = poles(k2_i);
  const auto nearest = [](const std::complex<double>& s, const Eigen::VectorXcd& set) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < set.size(); ++i) best = std::min(best, std::abs(s - set[i]));
    return best;
  };
  // The plant's step is semi-implicit Euler with the torque held: v+ = v + dt M^-1 (-K_q q -
  // C_q v), q+ = q + dt v+. Its Phi for a joint damping C_q, against the fitted one.
  const Eigen::Matrix3d k_q = jac.transpose() * k.asDiagonal() * jac;
  const auto discrete = [&](const Eigen::Matrix3d& c_q) {
    const Eigen::Matrix3d a_q = -dt * mass.inverse() * k_q;
    const Eigen::Matrix3d a_v = Eigen::Matrix3d::Identity() - dt * mass.inverse() * c_q;
    Eigen::MatrixXd phi(6, 6);
    phi << Eigen::Matrix3d::Identity() + dt * a_q, dt * a_v, a_q, a_v;
    return phi;
  };
  const Eigen::MatrixXd fitted = phi_t.transpose();
  const double miss_task = (discrete(k2_i + jac.transpose() * damping.asDiagonal() * jac) - fitted)
                               .cwiseAbs()
                               .maxCoeff();
  const double miss_joint =
      (discrete(k2_i + Eigen::Matrix3d(damping.asDiagonal())) - fitted).cwiseAbs().maxCoeff();
  const double miss_undamped = (discrete(k2_i) - fitted).cwiseAbs().maxCoeff();
  std::cout << "impedance on the skewed Cartesian arm: fit residual " << residual
            << "; fitted Phi against the task-damping loop " << miss_task
            << ", joint-space damping " << miss_joint << ", no D " << miss_undamped << "\n";
  EXPECT_LT(miss_task, 1e-9);
  EXPECT_GT(miss_joint, 1e-3);
  EXPECT_GT(miss_undamped, 1e-3);
  for (Eigen::Index i = 0; i < measured.size(); ++i) {
    const std::complex<double> s = measured[i];
    const double scale = std::abs(s) * dt * std::abs(s);
    std::cout << "  measured pole " << s << " /s: to the task-damping prediction "
              << nearest(s, task) / scale << " |s|^2 dt, to joint-space damping "
              << nearest(s, joint) / scale << ", without D " << nearest(s, undamped) / scale
              << "\n";
    EXPECT_LT(nearest(s, task), 2.0 * scale) << "pole " << s;
  }
  EXPECT_LT(residual, 1e-10);
}

}  // namespace
}  // namespace arm::controller
