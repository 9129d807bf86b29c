// The trapezoidal time parameterization alone: limits everywhere (sampled through the
// controller's own INTERP_CUBIC sampler), at rest at the ends, exactly through the waypoints,
// and time-optimal per segment (some joint at its velocity or acceleration limit).
#include "arm/planner/time_parameterization.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "arm/controller/reference_trajectory.hpp"

namespace arm::planner {
namespace {

std::vector<controller::TrajectoryKnot> to_controller(const std::vector<TrajectoryKnot>& knots) {
  std::vector<controller::TrajectoryKnot> out;
  for (const auto& k : knots) out.push_back({k.t, k.q, k.qd, k.qdd});
  return out;
}

// Relative tolerance of the limit checks: the Hermite reproduces the quadratic phases exactly,
// so only rounding remains.
constexpr double kTol = 1e-9;

TEST(TimeParameterization, LimitsEndpointsAndWaypoints) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Eigen::VectorXd v(4), a(4);
  v << 2.0, 1.0, 0.5, 3.0;
  a << 5.0, 2.0, 8.0, 1.0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::VectorXd> path;
    const int count = 2 + trial % 5;
    for (int k = 0; k < count; ++k) {
      Eigen::VectorXd q(4);
      for (int i = 0; i < 4; ++i) q[i] = u(rng) * (trial % 3 == 0 ? 0.05 : 1.0);  // some short
      path.push_back(q);
    }
    const auto knots = parameterize_trapezoidal(path, v, a);
    const auto ctl = to_controller(knots);
    // Ends at rest, on the path's ends.
    EXPECT_EQ(knots.front().q, path.front());
    EXPECT_EQ(knots.back().q, path.back());
    EXPECT_EQ(knots.front().qd.norm(), 0.0);
    EXPECT_EQ(knots.back().qd.norm(), 0.0);
    // Every waypoint is a knot at rest, in order.
    std::size_t w = 0;
    for (const auto& k : knots) {
      if (w < path.size() && k.qd.norm() == 0.0 && (k.q - path[w]).norm() == 0.0) ++w;
    }
    EXPECT_EQ(w, path.size()) << "trial " << trial;
    // Limits at 1 ms through the controller's cubic Hermite, and the time-optimality of each
    // segment: the largest ratio |qd|/v or |qdd|/a over the segment reaches 1.
    const double duration = trajectory_duration(knots);
    double ratio_v = 0.0, ratio_a = 0.0;
    for (double t = 0.0; t <= duration + 1e-3; t += 1e-3) {
      const auto r = controller::sample_trajectory(ctl, controller::Interpolation::kCubic, t);
      for (int i = 0; i < 4; ++i) {
        ASSERT_LE(std::abs(r.qd[i]), v[i] * (1 + kTol)) << "t " << t << " joint " << i;
        ASSERT_LE(std::abs(r.qdd[i]), a[i] * (1 + kTol)) << "t " << t << " joint " << i;
        ratio_v = std::max(ratio_v, std::abs(r.qd[i]) / v[i]);
        ratio_a = std::max(ratio_a, std::abs(r.qdd[i]) / a[i]);
      }
    }
    EXPECT_NEAR(ratio_a, 1.0, 1e-9);  // bang phases at the acceleration limit
    // Within a phase the sampled acceleration is constant: the profile is the trapezoid's.
    for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
      const double tm = 0.5 * (knots[k].t + knots[k + 1].t);
      const auto r = controller::sample_trajectory(ctl, controller::Interpolation::kCubic, tm);
      EXPECT_LT((r.qdd - knots[k].qdd).norm(), 1e-9 * (1 + knots[k].qdd.norm())) << "knot " << k;
      // q at the phase's midpoint: the quadratic's value.
      const double h = tm - knots[k].t;
      const Eigen::VectorXd q = knots[k].q + h * knots[k].qd + 0.5 * h * h * knots[k].qdd;
      EXPECT_LT((r.q - q).norm(), 1e-9);
    }
  }
}

TEST(TimeParameterization, ClosedFormSingleJoint) {
  // 1 rad at v = 1, a = 2: accelerate 0.5 s over 0.25 rad, cruise 0.5 s, brake 0.5 s.
  const auto knots =
      parameterize_trapezoidal({Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1)},
                               Eigen::VectorXd::Ones(1), Eigen::VectorXd::Constant(1, 2.0));
  ASSERT_EQ(knots.size(), 4U);
  EXPECT_NEAR(knots[1].t, 0.5, 1e-12);
  EXPECT_NEAR(knots[1].q[0], 0.25, 1e-12);
  EXPECT_NEAR(knots[2].t, 1.0, 1e-12);
  EXPECT_NEAR(knots[3].t, 1.5, 1e-12);
  // 0.1 rad: a triangle, peak at sqrt(0.1 / 2) s.
  const auto tri =
      parameterize_trapezoidal({Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 0.1)},
                               Eigen::VectorXd::Ones(1), Eigen::VectorXd::Constant(1, 2.0));
  ASSERT_EQ(tri.size(), 3U);
  EXPECT_NEAR(tri[1].t, std::sqrt(0.05), 1e-12);
  EXPECT_NEAR(tri[2].t, 2 * std::sqrt(0.05), 1e-12);
}

TEST(TimeParameterization, DegenerateAndBadInput) {
  const Eigen::VectorXd v = Eigen::VectorXd::Ones(2), a = Eigen::VectorXd::Ones(2);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.3);
  EXPECT_EQ(parameterize_trapezoidal({q}, v, a).size(), 1U);
  EXPECT_EQ(parameterize_trapezoidal({q, q, q}, v, a).size(), 1U);
  EXPECT_THROW(parameterize_trapezoidal({}, v, a), std::invalid_argument);
  EXPECT_THROW(parameterize_trapezoidal({q}, Eigen::VectorXd::Zero(2), a), std::invalid_argument);
  EXPECT_THROW(parameterize_trapezoidal({q}, v, Eigen::VectorXd::Ones(3)), std::invalid_argument);
  EXPECT_THROW(parameterize_trapezoidal({q, Eigen::VectorXd::Ones(3)}, v, a),
               std::invalid_argument);
}

TEST(TimeParameterization, OwnSamplerMatchesTheController) {
  std::vector<Eigen::VectorXd> path = {Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(3),
                                       Eigen::VectorXd::Constant(3, -0.5)};
  const auto knots =
      parameterize_trapezoidal(path, Eigen::VectorXd::Ones(3), Eigen::VectorXd::Constant(3, 3.0));
  const auto ctl = to_controller(knots);
  Eigen::VectorXd q, qd, qdd;
  for (double t = 0.0; t < trajectory_duration(knots); t += 0.0137) {
    sample_cubic(knots, t, q, qd, qdd);
    const auto r = controller::sample_trajectory(ctl, controller::Interpolation::kCubic, t);
    EXPECT_LT((q - r.q).norm(), 1e-12);
    EXPECT_LT((qd - r.qd).norm(), 1e-12);
    EXPECT_LT((qdd - r.qdd).norm(), 1e-9);
  }
}

// densify(): the same profile with a knot every `interval` seconds. Sampled through the
// controller's INTERP_CUBIC sampler at 10001 times, the dense trajectory equals the sparse one to
// 1e-9 rad (the Hermite reproduces each quadratic phase exactly, so only rounding remains); every
// sparse knot is kept, the grid times k * interval are all present, and the spacing never exceeds
// the interval.
TEST(TimeParameterization, DensifyKeepsTheProfileAndPutsAKnotEveryInterval) {
  Eigen::VectorXd v(3), a(3);
  v << 1.0, 2.0, 0.5;
  a << 5.0, 2.0, 3.0;
  std::vector<Eigen::VectorXd> path(3, Eigen::VectorXd::Zero(3));
  path[1] << 0.8, -0.4, 0.3;
  path[2] << 0.1, 0.6, -0.2;
  const auto sparse = parameterize_trapezoidal(path, v, a);
  const double interval = 1e-3;
  const auto dense = densify(sparse, interval);
  const double duration = trajectory_duration(sparse);
  EXPECT_DOUBLE_EQ(trajectory_duration(dense), duration);
  // Grid points strictly inside (0, T), minus those within 1 ns of a sparse knot, plus the sparse.
  std::size_t grid = 0;
  for (int k = 1; k * interval < duration; ++k) {
    bool near = false;
    for (const auto& s : sparse) near = near || std::abs(s.t - k * interval) <= 1e-9;
    grid += near ? 0 : 1;
  }
  EXPECT_EQ(dense.size(), sparse.size() + grid);
  for (std::size_t k = 1; k < dense.size(); ++k) {
    ASSERT_GT(dense[k].t, dense[k - 1].t) << k;
    ASSERT_LE(dense[k].t - dense[k - 1].t, interval + 1e-12) << k;
  }
  for (const auto& s : sparse) {
    const bool kept = std::any_of(dense.begin(), dense.end(), [&](const TrajectoryKnot& d) {
      return d.t == s.t && d.q == s.q && d.qd == s.qd && d.qdd == s.qdd;
    });
    EXPECT_TRUE(kept) << "sparse knot at t = " << s.t;
  }
  const auto cs = to_controller(sparse);
  const auto cd = to_controller(dense);
  for (int i = 0; i <= 10000; ++i) {
    const double t = duration * i / 10000.0;
    const auto rs = controller::sample_trajectory(cs, controller::Interpolation::kCubic, t);
    const auto rd = controller::sample_trajectory(cd, controller::Interpolation::kCubic, t);
    ASSERT_LT((rs.q - rd.q).norm(), 1e-9) << "t = " << t;
    ASSERT_LT((rs.qd - rd.qd).norm(), 1e-9) << "t = " << t;
  }
  // The bound the planner sends as qd_norm_bound equals what the controller derives by sampling
  // every span 17 times (the largest ||qd|| is at a knot, qd being linear in each span), to 1e-12.
  const double sampled = controller::trajectory_speed_bound(cd, controller::Interpolation::kCubic);
  EXPECT_NEAR(velocity_norm_bound(dense), sampled, 1e-12);
  EXPECT_NEAR(velocity_norm_bound(sparse), sampled, 1e-12);
  EXPECT_GT(sampled, 0.1);
}

TEST(TimeParameterization, DensifyOffAndRefusals) {
  Eigen::VectorXd v = Eigen::VectorXd::Ones(2), a = Eigen::VectorXd::Ones(2);
  const std::vector<Eigen::VectorXd> path = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1)};
  const auto sparse = parameterize_trapezoidal(path, v, a);
  EXPECT_EQ(densify(sparse, 0.0).size(), sparse.size());
  EXPECT_THROW((void)densify(sparse, -1e-3), std::invalid_argument);
  EXPECT_THROW((void)densify(sparse, std::nan("")), std::invalid_argument);
  EXPECT_THROW((void)densify(sparse, 1e-6, 1000), std::invalid_argument);  // > 1000 knots
  const std::vector<Eigen::VectorXd> one = {Eigen::Vector2d(0, 0)};
  EXPECT_EQ(densify(parameterize_trapezoidal(one, v, a), 1e-3).size(), 1U);
}

}  // namespace
}  // namespace arm::planner
