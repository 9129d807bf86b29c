// ReferenceInForce: the set point, the trajectory taken (re-sends not), "start now", the
// generation a set point bumps, and what the certificate reads of it (stepped, delta_0).
// Exact comparisons: every value is copied or sampled at a knot, never computed in between.
#include "reference_in_force.hpp"

#include <gtest/gtest.h>

#include <utility>

namespace arm::controller {
namespace {

PreparedReference trajectory(std::int32_t version, Interpolation interpolation,
                             std::vector<double> knot_q) {
  PreparedReference p;
  p.sender_id = 99;
  p.trajectory_id = 7;
  p.version = version;
  p.interpolation = interpolation;
  p.speed_bound = 0.5;
  for (std::size_t k = 0; k < knot_q.size(); ++k) {
    TrajectoryKnot knot;
    knot.t = static_cast<double>(k);
    knot.q = Eigen::VectorXd::Constant(2, knot_q[k]);
    knot.qd = Eigen::VectorXd::Zero(2);
    knot.qdd = Eigen::VectorXd::Zero(2);
    p.knots.push_back(std::move(knot));
  }
  return p;
}

TEST(ReferenceInForce, ASetPointHoldsWithZeroVelocityAtAnyTime) {
  ReferenceInForce r(2);
  EXPECT_FALSE(r.has_set_point());
  r.set_point(Eigen::Vector2d(0.25, -0.5));
  for (std::int64_t utime : {0, 1'000'000, 5'000'000}) {
    const Reference ref = r.at(utime);
    EXPECT_EQ(ref.q, Eigen::Vector2d(0.25, -0.5));
    EXPECT_EQ(ref.qd, Eigen::Vector2d::Zero());
    EXPECT_EQ(ref.qdd, Eigen::Vector2d::Zero());
  }
  EXPECT_FALSE(r.following_trajectory());
  EXPECT_EQ(r.speed_bound(), 0.0);
  EXPECT_EQ(r.key().version, -1);
}

// start_utime 0 is "at the first state after it was taken": sampled first at 3 s, the knot of
// t = 1 s is reached at 4 s.
TEST(ReferenceInForce, ATrajectoryWithoutStartTimeStartsAtItsFirstSample) {
  ReferenceInForce r(2);
  r.set_point(Eigen::Vector2d::Zero());
  ASSERT_TRUE(r.take(trajectory(0, Interpolation::kLinear, {1.0, 2.0})));
  EXPECT_TRUE(r.changed());
  EXPECT_EQ(r.at(3'000'000).q, Eigen::Vector2d::Constant(1.0));
  EXPECT_EQ(r.start_utime(), 3'000'000);
  EXPECT_EQ(r.at(4'000'000).q, Eigen::Vector2d::Constant(2.0));
  EXPECT_EQ(r.speed_bound(), 0.5);
  EXPECT_FALSE(r.stepped()) << "linear interpolation is not held in steps";
}

TEST(ReferenceInForce, AReSendIsNotTakenAHigherVersionIs) {
  ReferenceInForce r(2);
  ASSERT_TRUE(r.take(trajectory(2, Interpolation::kLinear, {1.0})));
  r.clear_changed();
  EXPECT_FALSE(r.take(trajectory(2, Interpolation::kLinear, {5.0})));
  EXPECT_FALSE(r.take(trajectory(1, Interpolation::kLinear, {5.0})));
  EXPECT_FALSE(r.changed());
  EXPECT_EQ(r.at(0).q, Eigen::Vector2d::Constant(1.0));
  EXPECT_TRUE(not_newer({99, 7, 2}, r.key()));
  EXPECT_FALSE(not_newer({99, 7, 3}, r.key()));
  EXPECT_FALSE(not_newer({98, 7, 1}, r.key())) << "another sender's trajectory is new";
  ASSERT_TRUE(r.take(trajectory(3, Interpolation::kLinear, {5.0})));
  EXPECT_EQ(r.at(0).q, Eigen::Vector2d::Constant(5.0));
  EXPECT_EQ(r.version(), 3);
}

TEST(ReferenceInForce, ASetPointDropsTheTrajectoryAndBumpsTheGeneration) {
  ReferenceInForce r(2);
  ASSERT_TRUE(r.take(trajectory(0, Interpolation::kHold, {1.0, 2.0})));
  EXPECT_TRUE(r.stepped()) << "hold interpolation with two distinct knots";
  const std::uint64_t before = r.generation();
  r.clear_changed();
  r.hold(Eigen::Vector2d(0.5, 0.25));
  EXPECT_EQ(r.generation(), before + 1);
  EXPECT_TRUE(r.changed());
  EXPECT_FALSE(r.following_trajectory());
  EXPECT_FALSE(r.stepped());
  EXPECT_EQ(r.trajectory_id(), 0);
  EXPECT_EQ(r.at(9'000'000).q, Eigen::Vector2d(0.5, 0.25));
  // After a set point, the same trajectory again is new (nothing is in force to re-send).
  EXPECT_TRUE(r.take(trajectory(0, Interpolation::kHold, {1.0})));
  EXPECT_FALSE(r.stepped()) << "one knot held is a set point, not steps";
}

}  // namespace
}  // namespace arm::controller
