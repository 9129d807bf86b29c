// validate(): bad objectives throw ObjectiveError whose message names the term and parameter.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "arm/task/objective.hpp"
#include "objective_fixtures.hpp"
#include "test_support.hpp"

namespace arm::task {
namespace {

using testing::base_objective;
using testing::every_term_kind;
using testing::make_term;

class Validate : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = model::testing::load_shipped("panda").model;
    good_ = base_objective(model_);
    good_.terms = every_term_kind(model_);
  }

  // Applies `edit` to a copy of the good objective and expects an ObjectiveError whose message
  // contains every one of `parts`.
  void expect_refused(const std::function<void(Objective&)>& edit,
                      const std::vector<std::string>& parts) {
    Objective o = good_;
    edit(o);
    try {
      validate(o, model_);
      ADD_FAILURE() << "accepted; expected a message with '" << parts.front() << "'";
    } catch (const ObjectiveError& e) {
      for (const std::string& p : parts) {
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
            << "message: " << e.what() << "\nlacks: " << p;
      }
    }
    EXPECT_THROW(ObjectiveData(model_, o), ObjectiveError);
  }

  model::Model model_;
  Objective good_;
};

TEST_F(Validate, AcceptsOneTermOfEveryKind) { EXPECT_NO_THROW(validate(good_, model_)); }

TEST_F(Validate, NegativeWeightNamesTheTermAndTheWeight) {
  expect_refused([](Objective& o) { o.terms[4].weight = -1.0; },
                 {"term 4 (firas all points)", "obstacle_firas", "weight", "-1"});
}

TEST_F(Validate, WrongParamCountNamesTheTermAndTheLayout) {
  expect_refused([](Objective& o) { o.terms[8].params.pop_back(); },
                 {"term 8 (navigation)", "expects 5 params", "kappa", "got 4"});
  expect_refused([](Objective& o) { o.terms[6].params.push_back(1.0); },
                 {"term 6 (curve trace)", "7 + 2m = 11", "got 12"});
  expect_refused([](Objective& o) { o.terms[0].params.push_back(1.0); },
                 {"term 0 (endpoint task)", "expects 0 params"});
}

TEST_F(Validate, NanParameterNamesTheParameter) {
  expect_refused([](Objective& o) { o.terms[5].params[1] = std::nan(""); },
                 {"term 5 (firas tool, id 3)", "params[1] (influence distance rho0)", "nan"});
  expect_refused([](Objective& o) { o.terms[6].params[9] = std::nan(""); },
                 {"term 6", "params[9] (a_31)", "not finite"});
}

TEST_F(Validate, OutOfRangeParametersNameTheParameterAndTheBound) {
  expect_refused([](Objective& o) { o.terms[4].params[1] = -0.1; },
                 {"term 4 (firas all points): kind obstacle_firas: params[1] (influence distance "
                  "rho0) must be > 0, got -0.1"});
  expect_refused([](Objective& o) { o.terms[4].params[2] = 0.5; },
                 {"params[2] (rho_min) must be < params[1]"});
  expect_refused([](Objective& o) { o.terms[8].params[0] = 0.5; },
                 {"term 8", "params[0] (kappa) must be >= 1"});
  expect_refused([](Objective& o) { o.terms[9].params[1] = 2.0; },
                 {"term 9 (joint limit)", "params[1] (s_min)"});
  expect_refused([](Objective& o) { o.terms[2].params.push_back(2.0); },
                 {"term 2", "params[2] (points"});
}

TEST_F(Validate, UnknownObstacleIdNamesTheTermAndTheId) {
  expect_refused([](Objective& o) { o.terms[3].params[0] = 42; },
                 {"term 3 (newton tool, id 2)", "params[0] (obstacle id) = 42"});
  expect_refused([](Objective& o) { o.obstacles[1].id = o.obstacles[0].id; }, {"used twice"});
}

TEST_F(Validate, NonUnitQuaternionsAreRefused) {
  expect_refused([](Objective& o) { o.terms[6].params[2] = 2.0; },
                 {"term 6 (curve trace)", "params[2..5] (curve frame quaternion", "unit norm"});
  expect_refused(
      [](Objective& o) {
        o.goal_kind = GoalKind::kTaskPose;
        o.goal_orientation = Eigen::Quaterniond(1.0, 0.5, 0.0, 0.0);
      },
      {"goal_orientation", "unit quaternion"});
  expect_refused([](Objective& o) { o.obstacles[2].pose.linear() *= 1.1; },
                 {"obstacle 2 (id 3, obstacle3)", "unit norm"});
}

TEST_F(Validate, MissingGoalNamesTheTermThatNeedsIt) {
  expect_refused([](Objective& o) { o.goal_kind = GoalKind::kJoint; },
                 {"term 0 (endpoint task)", "needs a task goal", "goal_kind is joint"});
  expect_refused([](Objective& o) { o.goal_kind = GoalKind::kTaskPosition; },
                 {"term 1 (endpoint joint)", "needs a joint goal"});
  expect_refused([](Objective& o) { o.q_goal.resize(3); }, {"q_goal has 3 entries", "7 joints"});
}

TEST_F(Validate, ObjectiveLevelMistakesAreNamed) {
  expect_refused([](Objective& o) { o.terms.clear(); }, {"no terms"});
  expect_refused([](Objective& o) { o.obstacles[0].dims[0] = 0.0; },
                 {"obstacle 0 (id 1, obstacle1)", "dims[0]"});
  expect_refused([](Objective& o) { o.goal_position.x() = INFINITY; }, {"goal_position"});
  EXPECT_THROW(tool_point(model_, "no_such_link", Eigen::Vector3d::Zero()), ObjectiveError);
}

TEST_F(Validate, GoalNoneIsEnoughForObstacleAndJointLimitTerms) {
  Objective o = good_;
  o.goal_kind = GoalKind::kNone;
  o.terms = {make_term(TermKind::kObstacleFiras, 1.0, {-1, 0.3, 0.01}),
             make_term(TermKind::kJointLimit, 1.0, {0.3, 0.01}, Space::kJoint)};
  EXPECT_NO_THROW(validate(o, model_));
}

}  // namespace
}  // namespace arm::task
