// Every term kind's gradient D_q eps~ against central finite differences of evaluate() at random
// configurations of planar_2link and panda, one term at a time and as weighted sums; the tool
// Jacobian and task gradient; clearance, goal error and the no-allocation contract's sizes.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <string>

#include "arm/model/kinematics.hpp"
#include "arm/task/objective.hpp"
#include "objective_fixtures.hpp"
#include "test_support.hpp"

namespace arm::task {
namespace {

using testing::base_objective;
using testing::every_term_kind;
using testing::make_term;

// Central differences with h = 1e-6 rad: truncation h^2 |eps'''| / 6 ~ 1e-13 |eps'''| and
// round-off ~ eps_mach |eps| / h ~ 2e-10 |eps|. The bound 1e-6 |fd| + 1e-8 (1 + |eps|) is
// well above both for the potentials here (curvature scale >= 1 cm, |eps| up to ~1e2 J), and an
// O(1) mistake in any term or joint fails it. Points exactly at a kink (rho = rho_min, the
// medial set of a box, the navigation free-space boundary) are C^0 only; random configurations
// land within h of one with probability ~1e-5 per point, which no seed here hits.
constexpr double kStep = 1e-6;

void expect_gradient_matches_finite_differences(const model::Model& model,
                                                const Objective& objective,
                                                const Eigen::VectorXd& q, const std::string& what) {
  ObjectiveData data(model, objective);
  ObjectiveData probe(model, objective);
  const double value = evaluate(model, objective, data, q);
  Eigen::VectorXd fd(model.dof());
  for (int k = 0; k < model.dof(); ++k) {
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(model.dof());
    dq[k] = kStep;
    fd[k] =
        (evaluate(model, objective, probe, q + dq) - evaluate(model, objective, probe, q - dq)) /
        (2.0 * kStep);
  }
  const double bound = 1e-6 * fd.norm() + 1e-8 * (1.0 + std::abs(value));
  EXPECT_LT((data.gradient - fd).norm(), bound)
      << what << " on " << model.name << " at q = " << q.transpose() << "\n analytic "
      << data.gradient.transpose() << "\n fd       " << fd.transpose();
}

class EveryTermKind : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { model_ = model::testing::load_shipped(GetParam()).model; }
  model::Model model_;
  std::mt19937 rng_{20261213};
};

TEST_P(EveryTermKind, GradientOfEachTermMatchesCentralFiniteDifferences) {
  const Objective base = base_objective(model_);
  for (const Term& term : every_term_kind(model_)) {
    Objective o = base;
    o.terms = {term};
    int active = 0;
    for (int s = 0; s < 25; ++s) {
      const Eigen::VectorXd q = model::testing::random_configuration(model_, rng_);
      expect_gradient_matches_finite_differences(model_, o, q, term.label);
      ObjectiveData data(model_, o);
      evaluate(model_, o, data, q);
      active += data.gradient.norm() > 0.0 ? 1 : 0;
    }
    // The test must exercise each term: a term that is zero everywhere proves nothing.
    EXPECT_GE(active, 5) << term.label << " is inactive at most sampled configurations";
  }
}

TEST_P(EveryTermKind, GradientOfWeightedSumIsSumOfWeightedGradients) {
  Objective all = base_objective(model_);
  all.terms = every_term_kind(model_);
  std::uniform_real_distribution<double> w(0.1, 3.0);
  for (Term& t : all.terms) t.weight *= w(rng_);
  ObjectiveData sum_data(model_, all);
  for (int s = 0; s < 25; ++s) {
    const Eigen::VectorXd q = model::testing::random_configuration(model_, rng_);
    expect_gradient_matches_finite_differences(model_, all, q, "weighted sum of every kind");
    const double v = evaluate(model_, all, sum_data, q);
    double v_sum = 0.0;
    Eigen::VectorXd g_sum = Eigen::VectorXd::Zero(model_.dof());
    for (std::size_t t = 0; t < all.terms.size(); ++t) {
      Objective one = all;
      one.terms = {all.terms[t]};
      ObjectiveData d(model_, one);
      v_sum += evaluate(model_, one, d, q);
      g_sum += d.gradient;
      // term_values[t] is the term's own value: the same computation, so to round-off.
      EXPECT_NEAR(sum_data.term_values[t], d.value, 1e-12 * (1.0 + std::abs(d.value)));
    }
    // Linearity of the gradient (Koditschek (1987), sec. 4.1.2: "the gradient is a linear
    // operator"); same
    // floating-point operations in another order, so ~1e-13 relative.
    EXPECT_NEAR(v, v_sum, 1e-12 * (1.0 + std::abs(v)));
    EXPECT_LT((sum_data.gradient - g_sum).norm(), 1e-12 * (1.0 + g_sum.norm()));
  }
}

TEST_P(EveryTermKind, TaskGradientMapsThroughTheToolJacobian) {
  // Terms on the tool point only: D_q eps~ = Dg^T D_y eps exactly (Koditschek (1987), sec. 4.2.2).
  Objective o = base_objective(model_);
  o.terms = {make_term(TermKind::kEndpointQuadratic, 3.0, {}),
             make_term(TermKind::kImpedance, 1.0, {200.0, 50.0, 400.0}),
             make_term(TermKind::kObstacleFiras, 0.002, {-1, 0.4, 0.005, 0})};
  ObjectiveData data(model_, o);
  model::Data md(model_);
  Eigen::MatrixXd jp(3, model_.dof());
  for (int s = 0; s < 20; ++s) {
    const Eigen::VectorXd q = model::testing::random_configuration(model_, rng_);
    evaluate(model_, o, data, q);
    const Eigen::Isometry3d ee = model::end_effector_pose(model_, md, q);
    EXPECT_LT((data.tool_position - ee.translation()).norm(), 1e-14);
    model::point_jacobian(model_, md, o.tool.body, o.tool.offset, jp);
    EXPECT_LT((data.tool_jacobian - jp).norm(), 1e-14);
    // Same products in another order: 1e-12 relative.
    EXPECT_LT((data.gradient - jp.transpose() * data.task_gradient).norm(),
              1e-12 * (1.0 + data.gradient.norm()));
    EXPECT_NEAR(data.goal_error, (ee.translation() - o.goal_position).norm(), 1e-14);
  }
}

TEST_P(EveryTermKind, ObstacleTermsOnAllControlPointsSeeMoreThanTheToolPoint) {
  Objective tool_only = base_objective(model_);
  tool_only.terms = {make_term(TermKind::kObstacleNewton, 0.01, {-1, 0.05, 0})};
  Objective all_points = tool_only;
  all_points.terms[0].params = {-1, 0.05};  // default: all points
  ObjectiveData a(model_, tool_only);
  ObjectiveData b(model_, all_points);
  const Eigen::VectorXd q = model::testing::random_configuration(model_, rng_);
  evaluate(model_, tool_only, a, q);
  evaluate(model_, all_points, b, q);
  EXPECT_GT(b.points.size(), 1U);
  // Every term of the tool-only sum is in the all-points sum, and the others are > 0.
  EXPECT_GT(b.value, a.value);
  EXPECT_TRUE(a.task_gradient.isApprox(b.task_gradient, 1e-12));
}

TEST_P(EveryTermKind, ClearanceIsSmallestSphereToSurfaceDistance) {
  const Objective o = [&] {
    Objective x = base_objective(model_);
    x.terms = {make_term(TermKind::kEndpointQuadratic, 1.0, {})};
    return x;
  }();
  ObjectiveData data(model_, o);
  model::Data md(model_);
  for (int s = 0; s < 10; ++s) {
    const Eigen::VectorXd q = model::testing::random_configuration(model_, rng_);
    evaluate(model_, o, data, q);
    const auto& frames = model::forward_kinematics(model_, md, q);
    double smallest = std::numeric_limits<double>::infinity();
    for (const ArmPoint& p : data.points) {
      const Eigen::Vector3d y =
          p.body < 0 ? p.offset : frames[static_cast<std::size_t>(p.body)] * p.offset;
      for (const Obstacle& ob : o.obstacles) {
        smallest = std::min(smallest, surface_distance(ob, y).distance - p.radius);
      }
    }
    EXPECT_DOUBLE_EQ(data.clearance, smallest);
  }
  Objective free = o;
  free.obstacles.clear();
  ObjectiveData fd(model_, free);
  evaluate(model_, free, fd, Eigen::VectorXd::Zero(model_.dof()));
  EXPECT_TRUE(std::isinf(fd.clearance));
}

INSTANTIATE_TEST_SUITE_P(Arms, EveryTermKind, ::testing::Values("planar_2link", "panda"),
                         model::testing::RobotName());

TEST(Evaluate, RefusesNonFiniteOrMissizedJointVectors) {
  const model::Model m = model::testing::load_shipped("planar_2link").model;
  Objective o = base_objective(m);
  o.terms = {make_term(TermKind::kEndpointQuadratic, 1.0, {})};
  ObjectiveData data(m, o);
  EXPECT_THROW(evaluate(m, o, data, Eigen::VectorXd::Zero(3)), ObjectiveError);
  EXPECT_THROW(evaluate(m, o, data, Eigen::Vector2d(0.1, std::nan(""))), ObjectiveError);
  Objective other = o;
  other.terms.push_back(o.terms[0]);
  EXPECT_THROW(evaluate(m, other, data, Eigen::Vector2d(0.1, 0.2)), ObjectiveError)
      << "data built for another objective";
}

TEST(Evaluate, TaskGradientIsNanWhenNoTermActsOnTheToolPoint) {
  const model::Model m = model::testing::load_shipped("planar_2link").model;
  Objective o = base_objective(m);
  o.terms = {make_term(TermKind::kJointLimit, 1.0, {0.5, 0.01}, Space::kJoint),
             make_term(TermKind::kEndpointQuadratic, 1.0, {}, Space::kJoint)};
  ObjectiveData data(m, o);
  evaluate(m, o, data, Eigen::Vector2d(3.0, -0.2));
  EXPECT_TRUE(data.task_gradient.array().isNaN().all());
  EXPECT_GT(data.gradient.norm(), 0.0);
}

TEST(Evaluate, EndpointQuadraticIsKoditscheksEquation19) {
  // eps = weight |y - y_d|^2 (no factor 1/2 in eq. 19): exact arithmetic on a known point.
  const model::Model m = model::testing::load_shipped("planar_2link").model;
  Objective o = base_objective(m);
  o.terms = {make_term(TermKind::kEndpointQuadratic, 2.0, {})};
  ObjectiveData data(m, o);
  const double v = evaluate(m, o, data, Eigen::Vector2d(0.0, 0.0));
  // At q = 0 the tool hangs at (0, 0, 0.6 - 0.52) = (0, 0, 0.08).
  const double expect = 2.0 * (0.3 * 0.3 + (0.45 - 0.08) * (0.45 - 0.08));
  EXPECT_NEAR(v, expect, 1e-14);
  EXPECT_NEAR(data.goal_error, std::sqrt(expect / 2.0), 1e-14);
}

}  // namespace
}  // namespace arm::task
