// The supervisor scenario (launch/scenarios/supervisor_wall_panda.yaml) in one process: plant,
// controller and planner nodes on memq://, built from the scenario exactly as arm-sim builds
// them. The test checks that the run reaches the goal, and the supervisor's decisions and the
// controller's hot-swaps come in the right order (gradient law -> stall at a local minimum ->
// OMPL plan -> computed-torque tracking -> gradient law at the goal). The launcher's end-to-end
// test runs the same file as separate processes and checks its expect: section from the log.
#include <gtest/gtest.h>

#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm/messages/decode.hpp"
#include "arm/planner/collision_checker.hpp"
#include "arm/task/objective.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "arm_msgs/supervisor_event_t.hpp"
#include "memq_scenario.hpp"

namespace arm::launch {
namespace {

using arm_msgs::supervisor_event_t;

// One message per (sender_id, seq): stall events and supervisor decisions are re-sent
// unchanged while they stand (counted in `resends`).
template <typename T>
struct Recorder {
  std::vector<T> all;
  int resends = 0;
  void on(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    auto m = messages::decode<T>(rbuf->data, static_cast<int>(rbuf->data_size));
    if (!m) return;
    for (const T& seen : all) {
      if (seen.sender_id == m->sender_id && seen.seq == m->seq) {
        ++resends;
        return;
      }
    }
    all.push_back(*m);
  }
};

TEST(SupervisorScenario, ThePandaIsPlannedAroundItsStallAndReachesTheGoalWithHandOversInOrder) {
  testing::MemqScenario run("supervisor_wall_panda.yaml", testing::MemqScenario::Planner::kRun);
  const Scenario& s = run.scenario();
  ASSERT_TRUE(run.planner_options().supervisor.enabled);
  Recorder<supervisor_event_t> decisions;
  Recorder<arm_msgs::controller_status_t> statuses;
  Recorder<arm_msgs::arm_state_t> states;
  Recorder<arm_msgs::stall_event_t> stalls;
  Recorder<arm_msgs::lyapunov_report_t> reports;
  run.lcm().subscribe(run.channel("LYAPUNOV"), &Recorder<arm_msgs::lyapunov_report_t>::on,
                      &reports);
  run.lcm().subscribe(run.channel("SUPERVISOR"), &Recorder<supervisor_event_t>::on, &decisions);
  run.lcm().subscribe(run.channel("CONTROLLER_STATUS"),
                      &Recorder<arm_msgs::controller_status_t>::on, &statuses);
  run.lcm().subscribe(run.channel("ARM_STATE"), &Recorder<arm_msgs::arm_state_t>::on, &states);
  run.lcm().subscribe(run.channel("ARM_STALL"), &Recorder<arm_msgs::stall_event_t>::on, &stalls);
  ASSERT_EQ(run.run(), 0);

  // The decisions, in order, each with the law it selected.
  std::string got;
  for (const auto& d : decisions.all) got += std::to_string(d.event) + ":" + d.law_name + " ";
  ASSERT_EQ(decisions.all.size(), 3U) << got;
  EXPECT_GE(decisions.resends, 5) << "the newest decision is re-sent every second";
  EXPECT_EQ(decisions.all[0].event, supervisor_event_t::EVENT_TASK);
  EXPECT_EQ(decisions.all[1].event, supervisor_event_t::EVENT_STALL_PLANNED)
      << decisions.all[1].reason;
  EXPECT_EQ(decisions.all[1].law_name, "computed_torque");
  EXPECT_EQ(decisions.all[1].to_mode, supervisor_event_t::MODE_TRACKING);
  EXPECT_EQ(decisions.all[2].event, supervisor_event_t::EVENT_NEAR_GOAL) << decisions.all[2].reason;
  EXPECT_EQ(decisions.all[2].law_name, "gradient");
  EXPECT_LT(decisions.all[2].goal_error, 0.02) << "handed back within handback_distance";
  // The stall that triggered the plan is the controller's one stall: a local minimum.
  ASSERT_EQ(stalls.all.size(), 1U);
  EXPECT_EQ(stalls.all[0].reason_code, arm_msgs::stall_event_t::STALL_LOCAL_MINIMUM)
      << stalls.all[0].reason;
  EXPECT_EQ(decisions.all[1].stall_seq, stalls.all[0].seq);
  EXPECT_GT(stalls.all[0].goal_error, 0.3) << "stalled in front of the wall, far from the goal";

  // The controller's active law along the run: gradient, computed_torque, gradient.
  std::vector<std::string> laws;
  for (const auto& st : statuses.all) {
    if (st.active_law.empty()) continue;  // a status before the first state activated a law
    if (laws.empty() || laws.back() != st.active_law) laws.push_back(st.active_law);
  }
  EXPECT_EQ(laws, (std::vector<std::string>{"gradient", "computed_torque", "gradient"}));
  ASSERT_FALSE(statuses.all.empty());
  EXPECT_EQ(statuses.all.back().num_refused, 0) << statuses.all.back().last_refusal_reason;

  // The goal is reached: the objective's goal error at the last state below 5 mm (the gradient
  // law converges on it; 5 mm is the scenario's expectation, well above its final error).
  ASSERT_FALSE(states.all.empty());
  const auto& last = states.all.back();
  const model::Model& m = s.robot_description.model;
  const Eigen::VectorXd q_end = Eigen::Map<const Eigen::VectorXd>(last.q.data(), m.dof());
  const auto objective = s.final_objective();
  task::ObjectiveData data(m, *objective);
  task::evaluate(m, *objective, data, q_end);
  EXPECT_LT(data.goal_error, 5e-3);

  // While tracking, every state the plant reached is clear of the wall and of itself (the plan
  // kept a 1 cm margin; computed torque with the exact model tracks it to well under that).
  planner::CollisionChecker checker(m, {.margin = 0.0, .acm_margin = 0.01});
  checker.set_obstacles(objective->obstacles);
  const std::int64_t from = decisions.all[1].state_seq, to = decisions.all[2].state_seq;
  int checked = 0;
  for (const auto& st : states.all) {
    if (st.seq < from || st.seq > to) continue;
    const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(st.q.data(), m.dof());
    ASSERT_TRUE(checker.is_valid(q)) << "state " << st.seq << " collides";
    ++checked;
  }
  EXPECT_GT(checked, 100);

  // The plant has the wall too (plant.contact is on by default and takes the task's obstacles),
  // and the whole run is contact-free: the gradient law's FIRAS term keeps the arm off the wall
  // and the plan's 1 cm margin keeps the tracked motion off it and off the arm itself. Exact:
  // one contact point in one state fails.
  ASSERT_TRUE(s.plant.contact.enabled);
  ASSERT_EQ(s.plant.contact.obstacles.size(), 1U);
  EXPECT_EQ(s.plant.contact.obstacles[0].id, objective->obstacles[0].id);
  long touching = 0;
  for (const auto& st : states.all) touching += st.num_contacts > 0 ? 1 : 0;
  EXPECT_EQ(touching, 0) << "states with a contact";

  // Both laws keep their certificates: no LYAPUNOV report is CERT_VIOLATED. Computed torque
  // tracks the trapezoidal plan with the exact model; the half step between the plant's q and
  // q' (lyapunov_monitor.hpp) made 1782 of its 2704 reports CERT_VIOLATED before the check
  // allowed it. Exact counts: statuses are decisions.
  long tracked = 0, certified = 0, violated = 0;
  std::string first;
  for (const auto& r : reports.all) {
    if (r.status == arm_msgs::lyapunov_report_t::CERT_VIOLATED) {
      ++violated;
      if (first.empty()) first = r.law_name + ": " + r.reason;
    }
    if (r.law_name != "computed_torque") continue;
    ++tracked;
    certified += r.status == arm_msgs::lyapunov_report_t::CERT_CERTIFIED ? 1 : 0;
  }
  EXPECT_EQ(violated, 0) << first;
  EXPECT_GT(tracked, 1000);
  EXPECT_EQ(certified, tracked);
}

}  // namespace
}  // namespace arm::launch
