// The arm-planner node on one memq:// LCM with the plant and controller nodes (the rigid 2-link
// arm): a request for an objective makes the controller follow it with the gradient law; an OMPL
// request publishes a trajectory the tracking law follows; bad requests are answered with the
// reason, malformed bytes are counted refusals.
#include <gtest/gtest.h>

#include <cmath>

#include "arm/controller/reference_trajectory.hpp"
#include "arm/model/kinematics.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "memq_fixture.hpp"
#include "planner_node.hpp"

namespace arm::planner {
namespace {

using namespace controller::memq_testing;  // NOLINT(google-build-using-namespace): the fixture
using arm_msgs::plan_status_t;
using arm_msgs::planner_request_t;

Eigen::Vector3d in_plane(double y, double z) { return {0.0, y, 0.6 + z}; }

planner_request_t request(std::int64_t id, const std::string& method) {
  planner_request_t m;
  m.utime = 0;
  m.sender_id = kTool;
  m.seq = id;
  m.request_id = id;
  m.method = method;
  m.execute = true;
  m.num_start_joints = 0;
  m.goal_kind = planner_request_t::GOAL_TASK_POSITION;
  m.num_joints = 0;
  for (int i = 0; i < 3; ++i) m.goal_position[i] = m.tool_point[i] = 0.0;
  m.goal_quaternion[0] = 1.0;
  m.goal_quaternion[1] = m.goal_quaternion[2] = m.goal_quaternion[3] = 0.0;
  m.tool_link = "";
  m.num_obstacles = 0;
  m.num_params = 0;
  m.time_limit = 2.0;
  return m;
}

// An RRTConnect request for a joint goal.
planner_request_t joint_goal_request(std::int64_t id, double q1, double q2) {
  planner_request_t m = request(id, "RRTConnect");
  m.goal_kind = planner_request_t::GOAL_JOINT;
  m.num_joints = 2;
  m.q_goal = {q1, q2};
  return m;
}

void set_goal(planner_request_t& m, const Eigen::Vector3d& y) {
  for (int i = 0; i < 3; ++i) m.goal_position[i] = y[i];
}

void param(planner_request_t& m, const std::string& name, double v) {
  m.param_names.push_back(name);
  m.param_values.push_back(v);
  m.num_params = static_cast<std::int32_t>(m.param_names.size());
}

struct Statuses {
  std::vector<plan_status_t> all;
  void on(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    if (auto s = decode<plan_status_t>(rbuf)) all.push_back(*s);
  }
};

PlannerNodeOptions planner_opts() {
  PlannerNodeOptions o;
  o.prefix = kPrefix;
  o.sender_id = 777;
  o.gradient_gains = {{"kd", {1.0}}};
  o.tracking_gains = {{"kp", {100.0}}, {"kd", {20.0}}};
  o.log = false;
  return o;
}

double tool_error(const model::Model& m, const arm_state_t& s, const Eigen::Vector3d& goal) {
  model::Data d(m);
  return (model::end_effector_pose(m, d, Eigen::Vector2d(s.q[0], s.q[1])).translation() - goal)
      .norm();
}

// pd_gravity holds the arm; at state 100 a request (method objective, goal 0.43 m out at the
// default goal weight 50 J/m^2) comes in: the planner answers SUCCESS with the objective it
// published, selects the gradient law (the swap bound is raised to 50 N m: the new law's first
// torque differs from pd_gravity's by the goal's pull, ~20 N m), and the arm reaches the goal.
TEST(PlannerNodeMemq, AnObjectiveRequestSelectsTheGradientLawWhichReachesTheGoal) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(8.0));
  controller::ControllerNodeOptions copt = controller_opts();
  copt.max_torque_jump = 50.0;
  controller::ControllerNode ctrl(lcm, robot, copt);
  PlannerNode planner(lcm, robot, planner_opts());
  Observer obs(lcm);
  Statuses plans;
  lcm.subscribe(std::string(kPrefix) + "/PLAN_STATUS", &Statuses::on, &plans);
  const Eigen::Vector3d goal = in_plane(0.25, -0.35);
  obs.script = [&](const arm_state_t& s) {
    if (s.seq != 100) return;
    planner_request_t m = request(1, "objective");
    set_goal(m, goal);
    lcm.publish(std::string(kPrefix) + "/PLANNER_REQUEST", &m);
  };
  ASSERT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(plans.all.size(), 1U);
  EXPECT_EQ(plans.all[0].result, plan_status_t::RESULT_SUCCESS) << plans.all[0].reason;
  EXPECT_TRUE(plans.all[0].executed);
  EXPECT_EQ(plans.all[0].objective_id, 1);
  EXPECT_EQ(obs.statuses.back().active_law, "gradient") << obs.statuses.back().last_refusal_reason;
  EXPECT_EQ(obs.statuses.back().active_objective_id, 1);
  EXPECT_LT(tool_error(robot.model, obs.states.back(), goal), 2e-3);
  EXPECT_GE(planner.counters().objective_resends, 5) << "re-sent every second of state time";
  EXPECT_EQ(ctrl.counters().objectives_accepted, 1) << "re-sends of the same version are ignored";
}

// An OMPL request (RRTConnect, joint goal): the planner publishes a trajectory, selects
// computed_torque, and the arm ends on the goal (within 1 mrad: computed torque with the exact
// model tracks the exact reference to ~1e-6 rad, the rest is the trajectory's end).
TEST(PlannerNodeMemq, AnOmplRequestPublishesATrajectoryTheTrackingLawFollows) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(8.0));
  controller::ControllerNode ctrl(lcm, robot, controller_opts());
  PlannerNode planner(lcm, robot, planner_opts());
  Observer obs(lcm);
  Statuses plans;
  lcm.subscribe(std::string(kPrefix) + "/PLAN_STATUS", &Statuses::on, &plans);
  const Eigen::Vector2d q_goal(1.2, -0.8);
  obs.script = [&](const arm_state_t& s) {
    if (s.seq != 100) return;
    const planner_request_t m = joint_goal_request(2, q_goal[0], q_goal[1]);
    lcm.publish(std::string(kPrefix) + "/PLANNER_REQUEST", &m);
  };
  ASSERT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(plans.all.size(), 1U);
  const auto& p = plans.all[0];
  ASSERT_EQ(p.result, plan_status_t::RESULT_SUCCESS) << p.reason;
  EXPECT_TRUE(p.executed);
  EXPECT_EQ(p.trajectory_id, 1);
  EXPECT_GT(p.trajectory_duration, 0.0);
  EXPECT_LT(p.trajectory_duration, 7.0) << "the run must see the trajectory end";
  EXPECT_EQ(obs.statuses.back().active_law, "computed_torque");
  EXPECT_EQ(obs.statuses.back().active_trajectory_id, 1);
  const auto& last = obs.states.back();
  EXPECT_LT(std::hypot(last.q[0] - q_goal[0], last.q[1] - q_goal[1]), 1e-3);
}

// One per (sender, seq): the planner re-sends the trajectory in force unchanged every second.
struct Trajectories {
  std::vector<arm_msgs::reference_trajectory_t> all;
  int resends = 0;
  void on(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    auto t = decode<arm_msgs::reference_trajectory_t>(rbuf);
    if (!t) return;
    if (!all.empty() && all.back().sender_id == t->sender_id && all.back().seq == t->seq) {
      ++resends;
      return;
    }
    all.push_back(*t);
  }
};

std::vector<controller::TrajectoryKnot> knots_of(const arm_msgs::reference_trajectory_t& t) {
  std::vector<controller::TrajectoryKnot> out;
  for (const auto& k : t.knots) {
    out.push_back({k.t, Eigen::Map<const Eigen::VectorXd>(k.q.data(), k.num_joints),
                   Eigen::Map<const Eigen::VectorXd>(k.qd.data(), k.num_joints),
                   Eigen::Map<const Eigen::VectorXd>(k.qdd.data(), k.num_joints)});
  }
  return out;
}

// A new request while a trajectory runs replaces it without a jump. The planner
// splices the new plan in at the first knot at rest at least trajectory_lead (0.1 s) ahead and
// publishes version 1 with the start the controller resolved for version 0 (its status says):
// sampled every 1 ms (the controller's sampler), version 1 equals version 0 up to the splice and
// its q and q' are continuous across it (a cubic Hermite between knots, so continuity holds to
// rounding: 1e-12); the arm ends on the second goal.
TEST(PlannerNodeMemq, ANewPlanWhileATrajectoryRunsIsSplicedInWithoutAJump) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(10.0));
  controller::ControllerNode ctrl(lcm, robot, controller_opts());
  PlannerNode planner(lcm, robot, planner_opts());
  Observer obs(lcm);
  Statuses plans;
  Trajectories trajectories;
  lcm.subscribe(std::string(kPrefix) + "/PLAN_STATUS", &Statuses::on, &plans);
  lcm.subscribe(std::string(kPrefix) + "/ARM_REFERENCE", &Trajectories::on, &trajectories);
  const Eigen::Vector2d first(1.2, -0.8), second(-0.6, 0.9);
  auto joint_request = [&](std::int64_t id, const Eigen::Vector2d& q) {
    const planner_request_t m = joint_goal_request(id, q[0], q[1]);
    lcm.publish(std::string(kPrefix) + "/PLANNER_REQUEST", &m);
  };
  obs.script = [&](const arm_state_t& s) {
    if (s.seq == 100) joint_request(1, first);
    if (s.seq == 900) joint_request(2, second);  // the first trajectory is still moving
  };
  ASSERT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(plans.all.size(), 2U);
  ASSERT_EQ(plans.all[1].result, plan_status_t::RESULT_SUCCESS) << plans.all[1].reason;
  EXPECT_NE(plans.all[1].reason.find("spliced"), std::string::npos) << plans.all[1].reason;
  ASSERT_EQ(trajectories.all.size(), 2U);
  const auto& a = trajectories.all[0];
  const auto& b = trajectories.all[1];
  EXPECT_EQ(b.version, 1);
  EXPECT_EQ(a.start_utime, 0) << "a fresh plan starts when the controller receives it";
  std::int64_t resolved = 0;  // where the controller started version 0, from its status
  for (const auto& st : obs.statuses) {
    if (st.active_trajectory_version == 0) resolved = st.active_trajectory_start_utime;
  }
  ASSERT_GT(resolved, 0);
  EXPECT_EQ(b.start_utime, resolved) << "the revision keeps the timing the controller resolved";
  const auto ka = knots_of(a), kb = knots_of(b);
  const double now = (0.9 - static_cast<double>(resolved) * 1e-6);  // state 900 at 0.9 s
  ASSERT_GT(ka.back().t, now) << "the first trajectory must still be running at the request";
  double splice = -1.0;
  for (std::size_t k = 0; k < kb.size(); ++k) {
    if (k >= ka.size() || kb[k].t != ka[k].t || kb[k].q != ka[k].q) break;
    splice = kb[k].t;
  }
  ASSERT_GE(splice, now + 0.1 - 1e-9) << "spliced at least trajectory_lead ahead";
  for (double t = 0.0; t <= splice; t += 1e-3) {
    const auto ra = controller::sample_trajectory(ka, controller::Interpolation::kCubic, t);
    const auto rb = controller::sample_trajectory(kb, controller::Interpolation::kCubic, t);
    ASSERT_LT((ra.q - rb.q).norm(), 1e-12) << "t = " << t;
  }
  const auto before =
      controller::sample_trajectory(kb, controller::Interpolation::kCubic, splice - 1e-9);
  const auto after =
      controller::sample_trajectory(kb, controller::Interpolation::kCubic, splice + 1e-9);
  EXPECT_LT((before.q - after.q).norm(), 1e-6);
  EXPECT_LT((before.qd - after.qd).norm(), 1e-6);
  EXPECT_LT(after.qd.norm(), 1e-6) << "at rest at the splice";
  const auto& last = obs.states.back();
  EXPECT_LT(std::hypot(last.q[0] - second[0], last.q[1] - second[1]), 1e-3);
  EXPECT_EQ(obs.statuses.back().active_trajectory_version, 1);
}

// Failures carry their reason in PLAN_STATUS; bytes that are no request are a refusal.
TEST(PlannerNodeMemq, BadRequestsAreAnsweredWithTheReasonAndGarbageIsRefused) {
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(0.3));
  controller::ControllerNode ctrl(lcm, robot, controller_opts());
  PlannerNode planner(lcm, robot, planner_opts());
  Observer obs(lcm);
  Statuses plans;
  lcm.subscribe(std::string(kPrefix) + "/PLAN_STATUS", &Statuses::on, &plans);
  obs.script = [&](const arm_state_t& s) {
    if (s.seq != 10) return;
    const std::string ch = std::string(kPrefix) + "/PLANNER_REQUEST";
    planner_request_t a = request(1, "no_such_method");
    lcm.publish(ch, &a);
    planner_request_t b = request(2, "objective");
    set_goal(b, in_plane(0.3, 0.0));
    param(b, "no_such_param", 1.0);
    lcm.publish(ch, &b);
    planner_request_t c = request(3, "navigation");  // two overlapping spheres: no sphere world
    set_goal(c, in_plane(0.3, 0.0));
    param(c, "workspace_radius", 0.5);
    for (int i = 0; i < 2; ++i) {
      arm_msgs::obstacle_t o;
      o.id = i + 1;
      o.name = "";
      o.shape = arm_msgs::obstacle_t::SHAPE_SPHERE;
      o.position[0] = 0.0;
      o.position[1] = 0.2 + 0.02 * i;
      o.position[2] = 0.6;
      o.quaternion[0] = 1.0;
      o.quaternion[1] = o.quaternion[2] = o.quaternion[3] = 0.0;
      o.dims[0] = 0.05;
      o.dims[1] = o.dims[2] = 0.0;
      c.obstacles.push_back(o);
    }
    c.num_obstacles = 2;
    lcm.publish(ch, &c);
    planner_request_t d = request(4, "RRTConnect");  // a task goal 3 m away
    set_goal(d, in_plane(3.0, 0.0));
    lcm.publish(ch, &d);
    const std::uint8_t junk[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    lcm.publish(ch, junk, sizeof junk);
  };
  ASSERT_EQ(plant.run(), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(plans.all.size(), 4U);
  EXPECT_EQ(plans.all[0].result, plan_status_t::RESULT_INVALID_REQUEST);
  EXPECT_NE(plans.all[0].reason.find("unknown method"), std::string::npos) << plans.all[0].reason;
  EXPECT_NE(plans.all[1].reason.find("no_such_param"), std::string::npos) << plans.all[1].reason;
  EXPECT_EQ(plans.all[2].result, plan_status_t::RESULT_INVALID_REQUEST);
  EXPECT_NE(plans.all[2].reason.find("guarantee"), std::string::npos) << plans.all[2].reason;
  EXPECT_EQ(plans.all[3].result, plan_status_t::RESULT_GOAL_UNREACHABLE) << plans.all[3].reason;
  ASSERT_EQ(obs.refusals.size(), 1U);
  EXPECT_EQ(obs.refusals[0].reason_code, refusal_t::REASON_DECODE_FAILED);
  EXPECT_EQ(planner.counters().inputs_refused, 1);
  EXPECT_EQ(obs.statuses.back().active_law, "pd_gravity") << "no failed request selects a law";
}

}  // namespace
}  // namespace arm::planner
