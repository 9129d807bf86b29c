// The navigation function (Rimon and Koditschek 1992) on sphere worlds in the plane of the
// planar_2link arm, with the tool point as a point in R^3: descent from many free starts reaches
// the goal when kappa >= the sufficient value check_navigation computes; at kappa = 1 a world
// built with an obstacle between goal and start has a spurious minimum where descent stalls;
// check_navigation refuses worlds that are not sphere worlds, with reasons.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <string>

#include "arm/task/objective.hpp"
#include "objective_fixtures.hpp"
#include "test_support.hpp"

namespace arm::task {
namespace {

using testing::make_obstacle;
using testing::make_term;

constexpr double kR0 = 0.6;  // workspace sphere about the planar arm's shoulder (0, 0, 0.6)
const Eigen::Vector3d kC0(0.0, 0.0, 0.6);

Objective sphere_world(const std::vector<std::pair<Eigen::Vector3d, double>>& balls,
                       const Eigen::Vector3d& goal, double kappa) {
  Objective o;
  o.goal_kind = GoalKind::kTaskPosition;
  o.goal_position = goal;
  int id = 1;
  for (const auto& [c, r] : balls) {
    o.obstacles.push_back(make_obstacle(id++, Obstacle::Shape::kSphere, c, {r, 0.0, 0.0}));
  }
  o.terms = {make_term(TermKind::kNavigation, 1.0, {kappa, kR0, kC0.x(), kC0.y(), kC0.z()})};
  return o;
}

// Three discs in the arm's y-z plane (x = 0) and a goal among them.
Objective three_disc_world(double kappa) {
  return sphere_world(
      {{{0.0, -0.25, 0.6}, 0.08}, {{0.0, 0.1, 0.3}, 0.07}, {{0.0, 0.2, 0.85}, 0.07}},
      {0.0, 0.3, 0.45}, kappa);
}

// A goal near the workspace boundary with a disc between it and the workspace centre: at
// kappa = 1 the convex workspace barrier -log(r0^2 - |y - c0|^2) outweighs the goal's pull
// along the circles about the disc on its far side, so the critical point behind the disc (on
// the goal-disc line) is a local minimum (numerically at y ~ -0.25 m); for larger kappa it is a
// saddle (Rimon and Koditschek 1992: it becomes one for every kappa above some bound).
Objective shadow_world(double kappa) {
  return sphere_world({{{0.0, 0.25, 0.6}, 0.15}}, {0.0, 0.48, 0.6}, kappa);
}

bool free_point(const Objective& o, const Eigen::Vector3d& y) {
  if ((y - kC0).norm() >= kR0) return false;
  for (const Obstacle& ob : o.obstacles) {
    if ((y - ob.pose.translation()).norm() <= ob.dims[0]) return false;
  }
  return true;
}

// Descent of phi at a point: steps along -grad phi / |grad phi| of adaptive length (x1.5 after a
// decrease of phi, x0.5 after a refusal), the discrete fall line of Koditschek (1987)'s 4.1
// gradient system. Returns the end point.
Eigen::Vector3d descend_phi(const Objective& o, Eigen::Vector3d y, int iterations) {
  Eigen::Vector3d g;
  double phi = evaluate_point(o, y, g);
  double step = 0.01;
  for (int i = 0; i < iterations && step > 1e-12; ++i) {
    if ((y - o.goal_position).norm() < 1e-4) break;
    const Eigen::Vector3d trial = y - step * g.normalized();
    Eigen::Vector3d gt;
    const double pt = evaluate_point(o, trial, gt);
    if (free_point(o, trial) && pt < phi) {
      y = trial;
      phi = pt;
      g = gt;
      step = std::min(1.5 * step, 0.05);
    } else {
      step *= 0.5;
    }
  }
  return y;
}

Eigen::Vector3d random_free_point(const Objective& o, std::mt19937& rng, bool planar) {
  std::uniform_real_distribution<double> u(-kR0, kR0);
  for (;;) {
    Eigen::Vector3d y = kC0 + Eigen::Vector3d(planar ? 0.0 : u(rng), u(rng), u(rng));
    if (free_point(o, y)) return y;
  }
}

TEST(Navigation, GradientAtAPointMatchesFiniteDifferences) {
  // Central differences, h = 1e-7 m; phi is O(1) with curvature scale >= ~1 cm here, so
  // truncation ~1e-10 and round-off ~1e-9 relative; 1e-6 relative catches any wrong factor.
  std::mt19937 rng(7);
  for (const double kappa : {1.0, 2.5, 6.0}) {
    const Objective o = three_disc_world(kappa);
    for (int s = 0; s < 200; ++s) {
      const Eigen::Vector3d y = random_free_point(o, rng, false);
      Eigen::Vector3d g;
      evaluate_point(o, y, g);
      Eigen::Vector3d fd;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e[k] = 1e-7;
        Eigen::Vector3d unused;
        fd[k] = (evaluate_point(o, y + e, unused) - evaluate_point(o, y - e, unused)) / 2e-7;
      }
      EXPECT_LT((g - fd).norm(), 1e-6 * fd.norm() + 1e-9)
          << "kappa " << kappa << " y " << y.transpose();
    }
  }
}

TEST(Navigation, ValueIsZeroAtTheGoalAndBelowOneInTheFreeSpace) {
  const Objective o = three_disc_world(3.0);
  Eigen::Vector3d g;
  EXPECT_EQ(evaluate_point(o, o.goal_position, g), 0.0);
  EXPECT_EQ(g.norm(), 0.0);
  std::mt19937 rng(3);
  for (int s = 0; s < 500; ++s) {
    const double phi = evaluate_point(o, random_free_point(o, rng, false), g);
    EXPECT_GE(phi, 0.0);
    EXPECT_LT(phi, 1.0);
  }
  // Inside an obstacle: the boundary value 1 with zero gradient (documented, not NaN).
  EXPECT_EQ(evaluate_point(o, o.obstacles[0].pose.translation(), g), 1.0);
  EXPECT_EQ(g.norm(), 0.0);
}

TEST(Navigation, WithSufficientKappaDescentFromRandomFreeStartsReachesTheGoal) {
  const model::Model m = model::testing::load_shipped("planar_2link").model;
  const NavigationCheck probe = check_navigation(three_disc_world(1.0), m);
  ASSERT_TRUE(std::isfinite(probe.kappa_sufficient)) << probe.reason;
  const Objective o = three_disc_world(probe.kappa_sufficient);
  const NavigationCheck check = check_navigation(o, m);
  ASSERT_TRUE(check.guaranteed) << check.reason;
  std::cout << "three-disc world: " << check.reason << "\n";
  EXPECT_NE(check.reason.find("numerical"), std::string::npos) << check.reason;
  std::mt19937 rng(11);
  for (int s = 0; s < 60; ++s) {
    const Eigen::Vector3d start = random_free_point(o, rng, s % 2 == 0);
    const Eigen::Vector3d end = descend_phi(o, start, 3000);
    // 1e-3 m: the descent stops within 1e-4 m of the goal unless it stalls somewhere else,
    // and a stall would be ~0.1 m away (behind an obstacle).
    EXPECT_LT((end - o.goal_position).norm(), 1e-3)
        << "kappa " << check.kappa << " start " << start.transpose() << " end " << end.transpose();
  }
}

TEST(Navigation, WithKappaOneAnObstacleShadowHoldsASpuriousMinimum) {
  const model::Model m = model::testing::load_shipped("planar_2link").model;
  const Objective o = shadow_world(1.0);
  // Starts on the far side of the disc, seen from the goal, off the goal-disc line (a start on
  // it stays on it, by symmetry): at kappa = 1 the fall lines end behind the disc.
  int stalled = 0;
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  for (const double z : {0.5, 0.55, 0.58, 0.63, 0.7}) {
    const Eigen::Vector3d end = descend_phi(o, {0.0, -0.45, z}, 3000);
    if ((end - o.goal_position).norm() > 0.05) {
      ++stalled;
      where = end;
    }
  }
  EXPECT_GE(stalled, 1) << "no start stalled at kappa = 1";
  EXPECT_LT(where.y(), 0.1) << "the stall is behind the obstacle: " << where.transpose();
  const NavigationCheck check = check_navigation(o, m);
  EXPECT_FALSE(check.guaranteed);
  EXPECT_GT(check.kappa_sufficient, 1.0) << check.reason;
  std::cout << "shadow world: " << check.reason << "\n";
  EXPECT_NE(check.reason.find("kappa = 1 < kappa_sufficient"), std::string::npos) << check.reason;
  // And with the sufficient kappa the same starts reach the goal.
  const Objective fixed = shadow_world(check.kappa_sufficient);
  for (const double z : {0.5, 0.55, 0.58, 0.63, 0.7}) {
    const Eigen::Vector3d end = descend_phi(fixed, {0.0, -0.45, z}, 3000);
    EXPECT_LT((end - fixed.goal_position).norm(), 1e-3) << "z " << z << " end " << end.transpose();
  }
}

TEST(Navigation, CheckRefusesOverlappingObstaclesWithAReason) {
  const model::Model m = model::testing::load_shipped("planar_2link").model;
  const Objective o =
      sphere_world({{{0.0, -0.2, 0.6}, 0.1}, {{0.0, -0.05, 0.6}, 0.1}}, {0.0, 0.3, 0.6}, 8.0);
  const NavigationCheck check = check_navigation(o, m);
  EXPECT_FALSE(check.guaranteed);
  EXPECT_NE(check.reason.find("overlap"), std::string::npos) << check.reason;
  EXPECT_NE(check.reason.find("obstacle 0 (id 1"), std::string::npos) << check.reason;
}

TEST(Navigation, CheckRefusesObstaclesOutsideTheWorkspaceAndGoalsInsideObstacles) {
  const model::Model m = model::testing::load_shipped("planar_2link").model;
  const NavigationCheck out =
      check_navigation(sphere_world({{{0.0, 0.55, 0.6}, 0.1}}, {0.0, -0.3, 0.6}, 8.0), m);
  EXPECT_FALSE(out.guaranteed);
  EXPECT_NE(out.reason.find("not inside the workspace sphere"), std::string::npos) << out.reason;
  const NavigationCheck goal =
      check_navigation(sphere_world({{{0.0, 0.3, 0.6}, 0.1}}, {0.0, 0.32, 0.6}, 8.0), m);
  EXPECT_FALSE(goal.guaranteed);
  EXPECT_NE(goal.reason.find("goal is not free"), std::string::npos) << goal.reason;
  const NavigationCheck far =
      check_navigation(sphere_world({{{0.0, 0.1, 0.6}, 0.1}}, {0.0, 0.0, 1.3}, 8.0), m);
  EXPECT_FALSE(far.guaranteed);
  EXPECT_NE(far.reason.find("goal is not inside the workspace"), std::string::npos) << far.reason;
}

TEST(Navigation, CheckSaysTheGuaranteeIsForPhiAloneWhenOtherTermsAreSummed) {
  const model::Model m = model::testing::load_shipped("planar_2link").model;
  Objective o = three_disc_world(64.0);
  o.terms.push_back(make_term(TermKind::kEndpointQuadratic, 1.0, {}));
  const NavigationCheck check = check_navigation(o, m);
  EXPECT_FALSE(check.guaranteed);
  EXPECT_NE(check.reason.find("phi alone"), std::string::npos) << check.reason;
  Objective none = o;
  none.terms = {make_term(TermKind::kEndpointQuadratic, 1.0, {})};
  EXPECT_NE(check_navigation(none, m).reason.find("no navigation term"), std::string::npos);
}

}  // namespace
}  // namespace arm::task
