// The planning pipeline on the 7-DOF Panda among five obstacles: every planner solves 20
// reproducible random queries, and the time-parameterized path, sampled every 1 ms through the
// controller's own INTERP_CUBIC sampler, is collision-free (zero margin) and within the joint
// limits, velocity and acceleration limits. 1 ms is the plant's and controller's period (launch
// scenarios, plant dt = 0.001 s): the controller never evaluates the reference more densely than
// that; at the Panda's speeds no link point moves more than ~3 mm between two samples. Then the
// result codes: start in collision, goal in collision, goal unreachable, timeout, invalid requests
// with their reasons, task goals and determinism.
#include "arm/planner/motion_planner.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "arm/controller/reference_trajectory.hpp"
#include "arm/model/data.hpp"
#include "arm/model/kinematics.hpp"
#include "arm/planner/planner_registry.hpp"
#include "motion_scene.hpp"
#include "test_support.hpp"

namespace arm::planner {
namespace {

using model::testing::load_shipped;

constexpr double kMargin = 0.01;  // [m] planning clearance (the default)
constexpr double kTol = 1e-9;     // relative tolerance of the limit checks (rounding only)

MotionPlannerOptions panda_options() {
  MotionPlannerOptions options;
  options.collision.margin = kMargin;
  options.acceleration_limits = panda_acceleration_limits();
  return options;
}

class PandaPlanning : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new model::Model(load_shipped("panda").model);
    planner_ = new MotionPlanner(*model_, panda_options());
    audit_ = new CollisionChecker(*model_, {.margin = 0.0, .acm_margin = kMargin});
    planner_->checker().set_obstacles(testing::panda_scene());
    audit_->set_obstacles(testing::panda_scene());
    queries_ = new std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>(
        testing::queries(*model_, testing::panda_scene(), 20, 20261213));
  }
  static void TearDownTestSuite() {
    delete queries_;
    delete audit_;
    delete planner_;
    delete model_;
  }
  static PlanRequest request(const std::string& planner, const Eigen::VectorXd& start,
                             const Eigen::VectorXd& goal) {
    PlanRequest r;
    r.planner = planner;
    r.q_start = start;
    r.q_goal = goal;
    r.obstacles = testing::panda_scene();
    // A bound on a hang, not a speed requirement: a query takes well under a second on a quiet
    // machine, but the sanitizers and a busy machine slow planning tenfold or more, and OMPL's
    // limit is wall time (PRM grows its roadmap in a thread of its own until a path exists).
    r.time_limit = 60.0;
    r.seed = 1;
    return r;
  }
  static Eigen::VectorXd ready() {
    Eigen::VectorXd q(7);
    q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
    return q;
  }
  static model::Model* model_;
  static MotionPlanner* planner_;
  static CollisionChecker* audit_;
  static std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>* queries_;
};
model::Model* PandaPlanning::model_ = nullptr;
MotionPlanner* PandaPlanning::planner_ = nullptr;
CollisionChecker* PandaPlanning::audit_ = nullptr;
std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>* PandaPlanning::queries_ = nullptr;

// Checks one successful outcome densely; returns the number of samples.
int audit_trajectory(const PlanOutcome& out, const Eigen::VectorXd& start,
                     const Eigen::VectorXd& goal, CollisionChecker& audit, const Eigen::VectorXd& v,
                     const Eigen::VectorXd& a) {
  std::vector<controller::TrajectoryKnot> knots;
  for (const auto& k : out.trajectory) knots.push_back({k.t, k.q, k.qd, k.qdd});
  EXPECT_LT((knots.front().q - start).norm(), 1e-12);
  EXPECT_LT((knots.back().q - goal).norm(), 1e-9);
  EXPECT_EQ(knots.front().qd.norm(), 0.0);
  EXPECT_EQ(knots.back().qd.norm(), 0.0);
  const double duration = out.trajectory_duration;
  const int samples = static_cast<int>(std::ceil(duration / 1e-3));
  for (int s = 0; s <= samples; ++s) {
    const double t = std::min(s * 1e-3, duration);
    const auto r = controller::sample_trajectory(knots, controller::Interpolation::kCubic, t);
    if (auto bad = audit.limit_violation(r.q, 1e-12)) {
      ADD_FAILURE() << "t " << t << ": " << *bad;
      return s;
    }
    for (int i = 0; i < r.q.size(); ++i) {
      if (std::abs(r.qd[i]) > v[i] * (1 + kTol) || std::abs(r.qdd[i]) > a[i] * (1 + kTol)) {
        ADD_FAILURE() << "t " << t << " joint " << i << ": qd " << r.qd[i] << " qdd " << r.qdd[i];
        return s;
      }
    }
    if (auto hit = audit.first_collision(r.q)) {
      ADD_FAILURE() << "t " << t << ": " << hit->first << " touches " << hit->second;
      return s;
    }
  }
  return samples + 1;
}

class EveryPlanner : public PandaPlanning, public ::testing::WithParamInterface<std::string> {};

TEST_P(EveryPlanner, SolvesTwentyReproducibleRandomQueriesCollisionFreeWithinLimits) {
  const auto wall = std::chrono::steady_clock::now();
  double planning = 0.0;
  int samples = 0;
  const auto checks = planner_->checker().num_checks();
  for (std::size_t k = 0; k < queries_->size(); ++k) {
    const auto& [start, goal] = (*queries_)[k];
    PlanRequest r = request(GetParam(), start, goal);
    r.seed = static_cast<std::uint32_t>(k + 1);
    // The one-tree planners reach a goal only by sampling it; OMPL's default bias (5 %) leaves
    // some of these goals, each behind an obstacle, unreached for seconds.
    if (GetParam() == "RRT" || GetParam() == "RRTstar") r.params = {{"goal_bias", 0.25}};
    const PlanOutcome out = planner_->plan(r);
    ASSERT_EQ(out.result, PlanResult::kSuccess) << "query " << k << ": " << out.reason;
    EXPECT_GE(out.num_waypoints, 2);
    EXPECT_GT(out.path_length, 0.0);
    EXPECT_GT(out.trajectory_duration, 0.0);
    planning += out.time_spent;
    samples += audit_trajectory(out, start, goal, *audit_, planner_->velocity_limits(),
                                planner_->acceleration_limits());
  }
  std::cout << GetParam() << ": 20 queries, plan+simplify+time " << planning << " s, " << samples
            << " samples audited, " << planner_->checker().num_checks() - checks
            << " planning checks, test wall "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count()
            << " s\n";
}

// Every planner of the registry's table: a planner added there runs here with the others.
std::vector<std::string> registry_planner_names() {
  std::vector<std::string> names;
  for (const auto& info : known_planners()) names.push_back(info.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Planners, EveryPlanner, ::testing::ValuesIn(registry_planner_names()),
                         [](const auto& p) { return std::string(p.param); });

TEST_F(PandaPlanning, StartInCollision) {
  PlanRequest r = request("RRTConnect", ready(), (*queries_)[0].second);
  model::Data data(*model_);
  const Eigen::Vector3d elbow = model::forward_kinematics(*model_, data, ready())[3].translation();
  task::Obstacle o;
  o.id = 9;
  o.name = "intruder";
  o.pose = Eigen::Isometry3d(Eigen::Translation3d(elbow));
  o.dims = {0.05, 0, 0};
  r.obstacles.push_back(o);
  const PlanOutcome out = planner_->plan(r);
  EXPECT_EQ(out.result, PlanResult::kStartInCollision);
  EXPECT_NE(out.reason.find("intruder"), std::string::npos) << out.reason;
  // Self-collision at the start (folded arm).
  Eigen::VectorXd folded(7);
  folded << 0.0, 1.0, 0.0, -3.0, 0.0, 1.5, 0.0;  // hand on link 1
  const PlanOutcome self = planner_->plan(request("RRTConnect", folded, ready()));
  EXPECT_EQ(self.result, PlanResult::kStartInCollision) << self.reason;
}

TEST_F(PandaPlanning, GoalInCollision) {
  Eigen::VectorXd folded(7);
  folded << 0.0, 1.0, 0.0, -3.0, 0.0, 1.5, 0.0;  // hand on link 1
  const PlanOutcome out = planner_->plan(request("RRTConnect", ready(), folded));
  EXPECT_EQ(out.result, PlanResult::kGoalInCollision) << out.reason;
  EXPECT_NE(out.reason.find("goal configuration collides"), std::string::npos) << out.reason;
  // A task goal inside an obstacle: every IK solution puts the flange into it.
  PlanRequest task = request("RRTConnect", ready(), Eigen::VectorXd());
  task.goal_kind = task::GoalKind::kTaskPosition;
  task.goal_position = testing::panda_scene()[0].pose.translation();  // the ball's centre
  task.params = {{"ik_restarts", 20}};
  const PlanOutcome inside = planner_->plan(task);
  EXPECT_EQ(inside.result, PlanResult::kGoalInCollision) << inside.reason;
}

TEST_F(PandaPlanning, GoalUnreachable) {
  PlanRequest r = request("RRTConnect", ready(), Eigen::VectorXd());
  r.goal_kind = task::GoalKind::kTaskPosition;
  r.goal_position = {3.0, 0.0, 0.5};  // 3 m away; the Panda reaches about 0.86 m
  r.params = {{"ik_restarts", 10}};
  const PlanOutcome out = planner_->plan(r);
  EXPECT_EQ(out.result, PlanResult::kGoalUnreachable);
  EXPECT_NE(out.reason.find("inverse kinematics"), std::string::npos) << out.reason;
  Eigen::VectorXd outside = ready();
  outside[3] = 0.5;  // joint4 must stay below -0.0698
  const PlanOutcome limits = planner_->plan(request("RRTConnect", ready(), outside));
  EXPECT_EQ(limits.result, PlanResult::kGoalUnreachable);
  EXPECT_NE(limits.reason.find("joint4"), std::string::npos) << limits.reason;
}

TEST_F(PandaPlanning, TaskGoalsReachTheToolPoint) {
  model::Data data(*model_);
  // A reachable position: the flange of another valid configuration.
  const Eigen::VectorXd other = (*queries_)[1].second;
  const Eigen::Isometry3d target = model::end_effector_pose(*model_, data, other);
  PlanRequest r = request("RRTConnect", ready(), Eigen::VectorXd());
  r.goal_kind = task::GoalKind::kTaskPosition;
  r.goal_position = target.translation();
  PlanOutcome out = planner_->plan(r);
  ASSERT_EQ(out.result, PlanResult::kSuccess) << out.reason;
  EXPECT_LT(
      (model::end_effector_pose(*model_, data, out.q_goal).translation() - target.translation())
          .norm(),
      1e-4);
  r.goal_kind = task::GoalKind::kTaskPose;
  r.goal_orientation = Eigen::Quaterniond(target.linear());
  out = planner_->plan(r);
  ASSERT_EQ(out.result, PlanResult::kSuccess) << out.reason;
  const Eigen::Isometry3d reached = model::end_effector_pose(*model_, data, out.q_goal);
  EXPECT_LT((reached.translation() - target.translation()).norm(), 1e-4);
  EXPECT_LT(Eigen::AngleAxisd(reached.linear().transpose() * target.linear()).angle(), 2e-3);
}

TEST_F(PandaPlanning, InvalidRequestsNameTheReason) {
  const auto& [start, goal] = (*queries_)[0];
  PlanOutcome out = planner_->plan(request("RRTFast", start, goal));
  EXPECT_EQ(out.result, PlanResult::kInvalidRequest);
  EXPECT_NE(out.reason.find("unknown planner 'RRTFast'"), std::string::npos) << out.reason;
  EXPECT_NE(out.reason.find("RRTConnect"), std::string::npos) << out.reason;
  EXPECT_NE(out.reason.find("BITstar"), std::string::npos) << out.reason;

  PlanRequest r = request("RRTConnect", start, goal);
  r.params = {{"rnage", 0.5}};
  out = planner_->plan(r);
  EXPECT_EQ(out.result, PlanResult::kInvalidRequest);
  EXPECT_NE(out.reason.find("unknown parameter 'rnage'"), std::string::npos) << out.reason;
  EXPECT_NE(out.reason.find("range"), std::string::npos) << out.reason;
  EXPECT_NE(out.reason.find("optimize_time"), std::string::npos) << out.reason;

  r.params = {{"velocity_scale", 2.0}};
  out = planner_->plan(r);
  EXPECT_EQ(out.result, PlanResult::kInvalidRequest);
  EXPECT_NE(out.reason.find("velocity_scale"), std::string::npos) << out.reason;

  r.params = {};
  r.time_limit = 0.0;
  EXPECT_EQ(planner_->plan(r).result, PlanResult::kInvalidRequest);
  r.time_limit = 1.0;
  r.q_start = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(planner_->plan(r).result, PlanResult::kInvalidRequest);
}

TEST_F(PandaPlanning, PlannerParametersAreApplied) {
  const auto& [start, goal] = (*queries_)[2];
  PlanRequest r = request("RRTConnect", start, goal);
  r.params = {{"range", 0.3}, {"velocity_scale", 0.5}, {"acceleration_limit", 2.0}};
  const PlanOutcome out = planner_->plan(r);
  ASSERT_EQ(out.result, PlanResult::kSuccess) << out.reason;
  const int samples = audit_trajectory(out, start, goal, *audit_, planner_->velocity_limits() * 0.5,
                                       Eigen::VectorXd::Constant(7, 2.0));
  EXPECT_GT(samples, 0);
}

TEST_F(PandaPlanning, Timeout) {
  const auto& [start, goal] = (*queries_)[3];
  PlanRequest r = request("RRTConnect", start, goal);
  r.time_limit = 1e-5;
  const PlanOutcome out = planner_->plan(r);
  EXPECT_EQ(out.result, PlanResult::kTimeout) << out.reason;
  EXPECT_NE(out.reason.find("time limit"), std::string::npos) << out.reason;
}

TEST_F(PandaPlanning, OptimizeTimeBoundsTheOptimalPlanners) {
  const auto& [start, goal] = (*queries_)[4];
  PlanRequest r = request("RRTstar", start, goal);
  r.params = {{"optimize_time", 0.3}};
  const PlanOutcome improved = planner_->plan(r);
  ASSERT_EQ(improved.result, PlanResult::kSuccess) << improved.reason;
  EXPECT_GE(improved.planning_time, 0.3);
  EXPECT_LT(improved.planning_time, 0.3 + 5.0);
}

TEST_F(PandaPlanning, DeterministicGivenTheSeed) {
  const auto& [start, goal] = (*queries_)[5];
  for (const char* name : {"RRTConnect", "RRTstar", "BITstar", "KPIECE1"}) {
    const PlanOutcome a = planner_->plan(request(name, start, goal));
    const PlanOutcome b = planner_->plan(request(name, start, goal));
    ASSERT_EQ(a.result, PlanResult::kSuccess) << name << ": " << a.reason;
    ASSERT_EQ(a.path.size(), b.path.size()) << name;
    for (std::size_t k = 0; k < a.path.size(); ++k) {
      EXPECT_EQ(a.path[k], b.path[k]) << name << " waypoint " << k;
    }
  }
}

}  // namespace
}  // namespace arm::planner
