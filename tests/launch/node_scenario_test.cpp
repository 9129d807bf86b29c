// arm-controller, arm-planner and arm-plant --scenario read their part of a scenario file
// themselves (controller/node/controller_scenario.hpp, planner/node/planner_scenario.hpp,
// plant/node/plant_scenario.hpp: the common part, the node's keys and its events) without the
// scenario library; arm-sim and the launcher map a loaded Scenario onto the same options
// (launch/sim/scenario_nodes.hpp). For every shipped scenario the two give the same options, field
// by field (exact: the same numbers read from the same text), so a lockstep run of the nodes in
// processes and of arm-sim stays the same.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "arm/config/scenario_file.hpp"
#include "arm/launch/scenario.hpp"
#include "controller_scenario.hpp"
#include "planner_scenario.hpp"
#include "plant_scenario.hpp"
#include "scenario_nodes.hpp"

namespace arm::launch {
namespace {

namespace fs = std::filesystem;

void expect_same(const controller::ControllerNodeOptions& a,
                 const controller::ControllerNodeOptions& b) {
  EXPECT_EQ(a.prefix, b.prefix);
  EXPECT_EQ(a.clock, b.clock);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.plugins, b.plugins);
  EXPECT_EQ(a.law, b.law);
  EXPECT_EQ(a.parameters, b.parameters);
  EXPECT_EQ(a.state_timeout, b.state_timeout);
  EXPECT_EQ(a.max_state_jump, b.max_state_jump);
  EXPECT_EQ(a.max_torque_jump, b.max_torque_jump);
  EXPECT_EQ(a.status_period, b.status_period);
  EXPECT_EQ(a.lyapunov_every, b.lyapunov_every);
  EXPECT_EQ(a.envelope_domain, b.envelope_domain);
  EXPECT_EQ(a.disturbance_bound, b.disturbance_bound);
  EXPECT_EQ(a.set_point, b.set_point);
  EXPECT_EQ(a.stall.velocity_threshold, b.stall.velocity_threshold);
  EXPECT_EQ(a.stall.gradient_threshold, b.stall.gradient_threshold);
  EXPECT_EQ(a.stall.task_gradient_threshold, b.stall.task_gradient_threshold);
  EXPECT_EQ(a.stall.sigma_threshold, b.stall.sigma_threshold);
  EXPECT_EQ(a.stall.goal_tolerance, b.stall.goal_tolerance);
  EXPECT_EQ(a.stall.dwell_time, b.stall.dwell_time);
  EXPECT_EQ(a.stall_resend_period, b.stall_resend_period);
  EXPECT_EQ(a.lyapunov_monitor.absolute_floor, b.lyapunov_monitor.absolute_floor);
  EXPECT_EQ(a.rest.speed, b.rest.speed);
  EXPECT_EQ(a.rest.dwell, b.rest.dwell);
  EXPECT_EQ(a.rest.tolerance, b.rest.tolerance);
  EXPECT_EQ(a.model_error.scale, b.model_error.scale);
  EXPECT_EQ(a.model_error.payload_mass, b.model_error.payload_mass);
  EXPECT_EQ(a.model_error.payload_com, b.model_error.payload_com);
  ASSERT_EQ(a.guard.has_value(), b.guard.has_value());
  if (a.guard) {
    EXPECT_EQ(a.guard->law, b.guard->law);
    EXPECT_EQ(a.guard->gains, b.guard->gains);
    EXPECT_EQ(a.guard->violations, b.guard->violations);
    EXPECT_EQ(a.guard->envelope, b.guard->envelope);
    EXPECT_EQ(a.guard->max_torque_jump, b.guard->max_torque_jump);
  }
  ASSERT_EQ(a.schedule.size(), b.schedule.size());
  for (std::size_t i = 0; i < a.schedule.size(); ++i) {
    SCOPED_TRACE(a.schedule[i].origin);
    EXPECT_EQ(a.schedule[i].kind, b.schedule[i].kind);
    EXPECT_EQ(a.schedule[i].at, b.schedule[i].at);
    EXPECT_EQ(a.schedule[i].law, b.schedule[i].law);
    EXPECT_EQ(a.schedule[i].parameters, b.schedule[i].parameters);
    EXPECT_EQ(a.schedule[i].set_point, b.schedule[i].set_point);
    EXPECT_EQ(a.schedule[i].origin, b.schedule[i].origin);
    ASSERT_EQ(a.schedule[i].objective == nullptr, b.schedule[i].objective == nullptr);
    if (a.schedule[i].objective) {
      EXPECT_EQ(a.schedule[i].objective->id, b.schedule[i].objective->id);
      EXPECT_EQ(a.schedule[i].objective->goal_kind, b.schedule[i].objective->goal_kind);
    }
  }
}

TEST(ControllerScenario, TheControllerReadsEveryShippedScenarioAsTheScenarioLibraryDoes) {
  int n = 0, events = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(ARM_SHARE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const std::string file = entry.path().string();
    const Scenario s = load_scenario(file);
    const controller::ControllerNodeOptions by_launch = controller_options(s);
    const controller::ControllerNodeOptions by_node =
        controller::controller_options_from(config::open_scenario_file(file), s.plant.dt);
    expect_same(by_node, by_launch);
    events += static_cast<int>(by_node.schedule.size());
    ++n;
  }
  EXPECT_GE(n, 5);
  EXPECT_GE(events, 2) << "the shipped scenarios have controller events to compare";
}

void expect_same(const planner::PlannerNodeOptions& a, const planner::PlannerNodeOptions& b) {
  EXPECT_EQ(a.prefix, b.prefix);
  EXPECT_EQ(a.gradient_law, b.gradient_law);
  EXPECT_EQ(a.gradient_gains, b.gradient_gains);
  EXPECT_EQ(a.tracking_law, b.tracking_law);
  EXPECT_EQ(a.tracking_gains, b.tracking_gains);
  EXPECT_EQ(a.acceleration_limit, b.acceleration_limit);
  EXPECT_EQ(a.knot_interval, b.knot_interval);
  EXPECT_EQ(a.resend_period, b.resend_period);
  EXPECT_EQ(a.trajectory_lead, b.trajectory_lead);
  const auto &sa = a.supervisor, &sb = b.supervisor;
  EXPECT_EQ(sa.enabled, sb.enabled);
  EXPECT_EQ(sa.planner, sb.planner);
  EXPECT_EQ(sa.params, sb.params);
  EXPECT_EQ(sa.time_limit, sb.time_limit);
  EXPECT_EQ(sa.handback_distance, sb.handback_distance);
  EXPECT_EQ(sa.settle_time, sb.settle_time);
  EXPECT_EQ(sa.tracking_hold, sb.tracking_hold);
  EXPECT_EQ(sa.reselect_period, sb.reselect_period);
  EXPECT_EQ(sa.max_attempts, sb.max_attempts);
  EXPECT_EQ(sa.reselects, sb.reselects);
  ASSERT_EQ(a.tasks.size(), b.tasks.size());
  for (std::size_t i = 0; i < a.tasks.size(); ++i) {
    EXPECT_EQ(a.tasks[i].at, b.tasks[i].at);
    EXPECT_EQ(a.tasks[i].origin, b.tasks[i].origin);
    EXPECT_EQ(a.tasks[i].objective.id, b.tasks[i].objective.id);
    EXPECT_EQ(a.tasks[i].objective.goal_kind, b.tasks[i].objective.goal_kind);
    EXPECT_EQ(a.tasks[i].objective.obstacles.size(), b.tasks[i].objective.obstacles.size());
  }
}

TEST(PlannerScenario, ThePlannerReadsEveryShippedScenarioAsTheScenarioLibraryDoes) {
  int n = 0, tasks = 0, supervised = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(ARM_SHARE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const std::string file = entry.path().string();
    const Scenario s = load_scenario(file);
    const config::ScenarioFile f = config::open_scenario_file(file);
    const auto laws = planner::scenario_laws(f);
    const planner::PlannerNodeOptions by_node =
        planner::planner_options_from(f, laws ? *laws : controller::default_registry(), s.plant.dt);
    expect_same(by_node, planner_options(s));
    tasks += static_cast<int>(by_node.tasks.size());
    supervised += by_node.supervisor.enabled ? 1 : 0;
    ++n;
  }
  EXPECT_GE(n, 5);
  EXPECT_GE(tasks, 1) << "the shipped scenarios have a task to compare";
  EXPECT_GE(supervised, 1) << "and a supervisor";
}

TEST(PlantScenario, ThePlantReadsEveryShippedScenarioAsTheScenarioLibraryDoes) {
  int n = 0, payloads = 0, obstacles = 0, obstacle_events = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(ARM_SHARE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const std::string file = entry.path().string();
    const Scenario s = load_scenario(file);
    const config::ScenarioFile f = config::open_scenario_file(file);
    const plant::PlantOptions plant = plant::read_plant_section(f);
    EXPECT_EQ(plant.dt, s.plant.dt);
    EXPECT_EQ(plant.motors, s.plant.motors);
    EXPECT_EQ(plant.max_command_age, s.plant.max_command_age);
    const plant::PlantNodeOptions a = plant::plant_node_options_from(f, plant);
    const plant::PlantNodeOptions b = plant_node_options(s);
    EXPECT_EQ(a.prefix, b.prefix);
    EXPECT_EQ(a.clock, b.clock);
    EXPECT_EQ(a.duration, b.duration);
    EXPECT_EQ(a.initial_q, b.initial_q);
    EXPECT_EQ(a.initial_q_origin, b.initial_q_origin);
    EXPECT_EQ(a.max_command_age, b.max_command_age);
    ASSERT_EQ(a.payloads.size(), b.payloads.size());
    for (std::size_t i = 0; i < a.payloads.size(); ++i) {
      EXPECT_EQ(a.payloads[i].at, b.payloads[i].at);
      EXPECT_EQ(a.payloads[i].mass, b.payloads[i].mass);
      EXPECT_EQ(a.payloads[i].com, b.payloads[i].com);
      EXPECT_EQ(a.payloads[i].origin, b.payloads[i].origin);
    }
    payloads += static_cast<int>(a.payloads.size());
    // The plant's contact world: the obstacles in force at t = 0 and the later changes, exactly.
    const plant::ObstacleSchedule schedule = plant::read_obstacle_schedule(f);
    const std::vector<plant::ContactObstacle>& world = schedule.initial;
    ASSERT_EQ(world.size(), s.plant.contact.obstacles.size());
    for (std::size_t i = 0; i < world.size(); ++i) {
      EXPECT_EQ(world[i].id, s.plant.contact.obstacles[i].id);
      EXPECT_EQ(world[i].shape.kind, s.plant.contact.obstacles[i].shape.kind);
      EXPECT_EQ(world[i].shape.size, s.plant.contact.obstacles[i].shape.size);
      EXPECT_TRUE(world[i].shape.origin.isApprox(s.plant.contact.obstacles[i].shape.origin, 0.0));
    }
    obstacles += static_cast<int>(world.size());
    ASSERT_EQ(a.obstacle_events.size(), b.obstacle_events.size());
    for (std::size_t i = 0; i < a.obstacle_events.size(); ++i) {
      const plant::ObstacleEvent& x = a.obstacle_events[i];
      const plant::ObstacleEvent& y = b.obstacle_events[i];
      EXPECT_EQ(x.at, y.at);
      EXPECT_EQ(x.objective_id, y.objective_id);
      EXPECT_EQ(x.origin, y.origin);
      EXPECT_TRUE(plant::same_obstacles(x.obstacles, y.obstacles)) << x.origin;
    }
    obstacle_events += static_cast<int>(a.obstacle_events.size());
    ++n;
  }
  EXPECT_GE(n, 5);
  EXPECT_GE(payloads, 1) << "the shipped scenarios have a payload event to compare";
  EXPECT_GE(obstacles, 1) << "and obstacles";
  EXPECT_GE(obstacle_events, 1) << "and an objective event after the start";
}

}  // namespace
}  // namespace arm::launch
