// sample_trajectory against closed forms: each interpolation reproduces the polynomial of its
// degree exactly (values and derivatives), and the ends behave as reference_trajectory_t says.
#include "arm/controller/reference_trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace arm::controller {
namespace {

TrajectoryKnot knot(double t, double q, double qd, double qdd) {
  TrajectoryKnot k;
  k.t = t;
  k.q = Eigen::VectorXd::Constant(2, q);
  k.qd = Eigen::VectorXd::Constant(2, qd);
  k.qdd = Eigen::VectorXd::Constant(2, qdd);
  return k;
}

// A polynomial p(t) and its derivatives, as knots at the given times.
template <typename P, typename D, typename DD>
std::vector<TrajectoryKnot> knots_of(P p, D dp, DD ddp, std::vector<double> times) {
  std::vector<TrajectoryKnot> out;
  for (double t : times) out.push_back(knot(t, p(t), dp(t), ddp(t)));
  return out;
}

// Tolerance 1e-12: the interpolants are exact for these polynomials; what remains is rounding of
// terms of order 1 to 10 in double precision.
TEST(ReferenceTrajectory, EachInterpolationIsExactOnThePolynomialOfItsDegree) {
  const std::vector<double> times{0.0, 0.3, 1.0, 1.7};
  struct Case {
    Interpolation kind;
    std::function<double(double)> p, dp, ddp;
  };
  const std::vector<Case> cases{
      {Interpolation::kLinear, [](double t) { return 0.5 - 2 * t; }, [](double) { return -2.0; },
       [](double) { return 0.0; }},
      {Interpolation::kCubic, [](double t) { return 1 - t + 2 * t * t - 0.7 * t * t * t; },
       [](double t) { return -1 + 4 * t - 2.1 * t * t; }, [](double t) { return 4 - 4.2 * t; }},
      {Interpolation::kQuintic,
       [](double t) { return 0.2 + t - 0.5 * std::pow(t, 3) + 0.3 * std::pow(t, 5); },
       [](double t) { return 1 - 1.5 * t * t + 1.5 * std::pow(t, 4); },
       [](double t) { return -3 * t + 6 * std::pow(t, 3); }},
  };
  for (const Case& c : cases) {
    const auto knots = knots_of(c.p, c.dp, c.ddp, times);
    for (double t = 0.0; t < 1.7; t += 0.0137) {
      const Reference r = sample_trajectory(knots, c.kind, t);
      ASSERT_NEAR(r.q[1], c.p(t), 1e-12) << static_cast<int>(c.kind) << " at " << t;
      ASSERT_NEAR(r.qd[1], c.dp(t), 1e-12) << static_cast<int>(c.kind) << " at " << t;
      ASSERT_NEAR(r.qdd[1], c.ddp(t), 1e-11) << static_cast<int>(c.kind) << " at " << t;
    }
  }
}

TEST(ReferenceTrajectory, HoldBeforeAndAfterFollowTheMessageContract) {
  const std::vector<TrajectoryKnot> k{knot(1.0, 0.5, 0.2, 0.1), knot(2.0, 1.0, 0.0, 0.0)};
  // Before the first knot: the first knot, as it is.
  Reference r = sample_trajectory(k, Interpolation::kCubic, 0.5);
  EXPECT_EQ(r.q[0], 0.5);
  EXPECT_EQ(r.qd[0], 0.2);
  EXPECT_EQ(r.qdd[0], 0.1);
  // After the last: its q, at rest.
  r = sample_trajectory(k, Interpolation::kQuintic, 3.0);
  EXPECT_EQ(r.q[0], 1.0);
  EXPECT_EQ(r.qd[0], 0.0);
  // Hold: the newest knot's q, zero derivatives.
  r = sample_trajectory(k, Interpolation::kHold, 1.5);
  EXPECT_EQ(r.q[0], 0.5);
  EXPECT_EQ(r.qd[0], 0.0);
  EXPECT_EQ(r.qdd[0], 0.0);
  // At a knot exactly: that knot.
  r = sample_trajectory(k, Interpolation::kLinear, 1.0);
  EXPECT_EQ(r.q[0], 0.5);
}

TEST(ReferenceTrajectory, SpeedBoundIsTheLargestSlopeOrSampledSpeed) {
  const std::vector<TrajectoryKnot> k{knot(0.0, 0.0, 0.0, 0.0), knot(1.0, 1.0, 0.0, 0.0),
                                      knot(1.5, 0.0, 0.0, 0.0)};
  // Two joints moving together: |q'| = sqrt(2) x the slope; the steepest segment falls 1 in 0.5 s.
  EXPECT_NEAR(trajectory_speed_bound(k, Interpolation::kLinear), 2.0 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(trajectory_speed_bound(k, Interpolation::kHold), 0.0);
  // Cubic with zero end speeds: the peak speed of a segment is 1.5 x its mean slope.
  EXPECT_NEAR(trajectory_speed_bound(k, Interpolation::kCubic), 1.5 * 2.0 * std::sqrt(2.0), 1e-12);
}

}  // namespace
}  // namespace arm::controller
