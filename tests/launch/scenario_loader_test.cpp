// The scenario loader: every shipped scenario loads; every bad input is refused with an error
// that names the file, the key and the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "temp_path.hpp"

namespace arm::launch {
namespace {

namespace fs = std::filesystem;

const fs::path kScenarios = fs::path(ARM_SHARE_DIR) / "scenarios";

TEST(ScenarioLoader, EveryShippedScenarioLoadsAndStatesAnOutcome) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(kScenarios)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const Scenario s = load_scenario(entry.path().string());
    EXPECT_EQ(s.cites.rfind("Koditschek (1987), ", 0), 0U)
        << "a shipped scenario's cites: names the part of Koditschek (1987) it demonstrates, "
           "as \"Koditschek (1987), sec. ...\": '"
        << s.cites << "'";
    EXPECT_GT(s.duration, 0.0);
    EXPECT_TRUE(s.clock.has_value());
    EXPECT_GT(s.expect.count(), 1) << "a shipped scenario states its expected outcome";
    EXPECT_TRUE(s.expect.certificate.has_value())
        << "a shipped scenario states what its certificate must do (expect.certificate)";
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(ScenarioLoader, FlagshipReadsEverySection) {
  const Scenario s = load_scenario((kScenarios / "hotswap_panda.yaml").string());
  EXPECT_EQ(s.robot_description.model.name, "panda");
  EXPECT_EQ(s.dof(), 7);
  EXPECT_EQ(*s.clock, Clock::kLockstep);
  EXPECT_DOUBLE_EQ(s.duration, 6.0);
  EXPECT_FALSE(s.plant.motors);
  EXPECT_DOUBLE_EQ(s.plant.fallback.kp, 50.0);
  EXPECT_EQ(s.controller.law, "pd_gravity");
  ASSERT_EQ(s.controller.parameters.at("kp").size(), 7U);
  ASSERT_EQ(s.events.size(), 2U);
  EXPECT_EQ(s.events[0].kind, ScenarioEvent::Kind::kSelect);
  EXPECT_EQ(s.events[0].law, "computed_torque");
  EXPECT_DOUBLE_EQ(s.events[0].at, 2.0);
  EXPECT_EQ(s.events[1].kind, ScenarioEvent::Kind::kSetPoint);
  EXPECT_EQ(s.final_set_point(), s.events[1].set_point);
  ASSERT_TRUE(s.expect.swaps);
  EXPECT_EQ(s.expect.swaps->size(), 1U);
}

struct Bad {
  const char* what;
  std::string yaml;
  std::vector<std::string> says;  // substrings of the error besides the file name
};

class BadScenario : public ::testing::TestWithParam<Bad> {};

TEST_P(BadScenario, ErrorNamesFileKeyAndReason) {
  const Bad& b = GetParam();
  const fs::path file =
      arm::test::unique_temp_path("arm_bad_scenario_" + std::string(b.what), ".yaml");
  {
    std::ofstream out(file);
    out << b.yaml;
  }
  try {
    (void)load_scenario(file.string());
    ADD_FAILURE() << b.what << ": accepted";
  } catch (const ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
    for (const auto& s : b.says)
      EXPECT_NE(msg.find(s), std::string::npos) << "'" << s << "' not in: " << msg;
  }
  fs::remove(file);
}

const std::string kHead = "robot: planar_2link\nclock: lockstep\nduration: 1.0\n";

INSTANTIATE_TEST_SUITE_P(
    Cases, BadScenario,
    ::testing::Values(
        Bad{"unknown_top_key", kHead + "speed: 3\n", {"'speed'", "unknown key", "allowed here"}},
        // The key that named the paper's section before cites: is an unknown key like any other;
        // the list of allowed keys shows the new name.
        Bad{"citation_under_its_old_key",
            kHead + "seed: \"4.2.1, Theorem 3, eq. 20\"\n",
            {"unknown key 'seed' (line 4)", "allowed here: name, description, cites,"}},
        Bad{"no_robot", "duration: 1\n", {"'robot'", "missing"}},
        Bad{"unknown_robot", "robot: r2d2\nduration: 1\n", {"'robot'", "unknown robot 'r2d2'"}},
        Bad{"bad_clock", "robot: planar_2link\nclock: fast\n", {"'clock'", "lockstep or realtime"}},
        Bad{"negative_duration", "robot: planar_2link\nduration: -1\n", {"'duration'", "> 0"}},
        Bad{"duration_text",
            "robot: planar_2link\nduration: long\n",
            {"'duration'", "finite number"}},
        Bad{"initial_q_size",
            kHead + "initial_q: [0.1]\n",
            {"'initial_q'", "1 entries", "2 joints"}},
        // The name becomes <build>/runs/<name>.lcm: a path in it wrote outside that directory.
        Bad{"name_path",
            kHead + "name: \"../../../../elsewhere/x\"\n",
            {"'name'", "not a plain file name", "letters, digits"}},
        Bad{"name_dotdot", kHead + "name: \"..\"\n", {"'name'", "not a plain file name"}},
        Bad{"name_space", kHead + "name: \"a b\"\n", {"'name'", "not a plain file name"}},
        Bad{"initial_q_range",
            kHead + "initial_q: [0.1, 4.0]\n",
            {"'initial_q[1]'", "4 rad is outside joint 'joint2''s range"}},
        // yaml-cpp keeps both entries and reads the first: the second would be ignored.
        Bad{"duplicate_top_key",
            kHead + "duration: 2.0\n",
            {"'duration'", "given twice", "lines 3 and 4"}},
        Bad{"duplicate_nested_key",
            kHead + "controller:\n  law: pd_gravity\n  law: computed_torque\n",
            {"'controller.law'", "given twice", "lines 5 and 6"}},
        Bad{"plant_key", kHead + "plant: {dtt: 0.001}\n", {"'plant.dtt'", "unknown key"}},
        Bad{"plant_dt", kHead + "plant: {dt: 1.0}\n", {"'plant.dt'", "(0, 0.1]"}},
        Bad{"controller_key",
            kHead + "controller: {lw: pd_gravity}\n",
            {"'controller.lw'", "unknown key"}},
        Bad{"unknown_law",
            kHead + "controller: {law: magic}\n",
            {"'controller.law'", "unknown law 'magic'", "pd_gravity"}},
        Bad{"unknown_gain",
            kHead + "controller: {law: pd_gravity, gains: {kq: 3}}\n",
            {"'controller.gains.kq'", "no parameter 'kq'", "kp, kd"}},
        Bad{"gain_index",
            kHead + "controller: {law: pd_setpoint, gains: {\"kp[5]\": 3}}\n",
            {"'controller.gains.kp[5]'", "out of range"}},
        Bad{"gain_value",
            kHead + "controller: {law: pd_gravity, gains: {kp: -3}}\n",
            {"'controller.gains'", "refuses", "kp"}},
        Bad{"negative_lyapunov_floor",
            kHead + "controller: {lyapunov_floor: -1.0e-18}\n",
            {"'controller.lyapunov_floor'", ">= 0"}},
        Bad{"rest_speed_zero",
            kHead + "controller: {rest: {speed: 0}}\n",
            {"'controller.rest.speed'", "> 0"}},
        Bad{"rest_dwell_negative",
            kHead + "controller: {rest: {dwell: -0.5}}\n",
            {"'controller.rest.dwell'", "> 0"}},
        Bad{"rest_tolerance_infinite",
            kHead + "controller: {rest: {tolerance: .inf}}\n",
            {"'controller.rest.tolerance'", "finite number"}},
        Bad{"rest_tolerance_text",
            kHead + "controller: {rest: {tolerance: wide}}\n",
            {"'controller.rest.tolerance'"}},
        Bad{"rest_key",
            kHead + "controller: {rest: {speeed: 1.0e-3}}\n",
            {"'controller.rest.speeed'", "unknown key"}},
        Bad{"guard_law",
            kHead + "controller: {guard: {law: pd_gravty}}\n",
            {"'controller.guard.law'", "unknown law 'pd_gravty'"}},
        Bad{"guard_gains",
            kHead + "controller: {guard: {gains: {kp: -1}}}\n",
            {"'controller.guard.gains'", "guard law 'pd_gravity' refuses its gains", "kp"}},
        Bad{"guard_violations",
            kHead + "controller: {guard: {violations: 0.5}}\n",
            {"'controller.guard.violations'", "whole number of reports >= 1"}},
        Bad{"guard_not_a_set_point_law",
            kHead + "controller: {guard: {law: gradient}}\n",
            {"'controller.guard", "does not follow a joint set point"}},
        Bad{"guard_key",
            kHead + "controller: {guard: {count: 3}}\n",
            {"'controller.guard", "count"}},
        Bad{"gains_without_law",
            kHead + "controller: {gains: {kp: 3}}\n",
            {"'controller.gains'", "need a law"}},
        Bad{"law_robot",
            kHead + "controller: {law: pole_placement}\n",
            {"'controller.law'", "refuses"}},
        Bad{"set_point_size",
            kHead + "controller: {law: pd_gravity, set_point: [1, 2, 3]}\n",
            {"'controller.set_point'", "3 entries"}},
        Bad{"timeout",
            kHead + "controller: {state_timeout: 0}\n",
            {"'controller.state_timeout'", "> 0"}},
        Bad{"event_both",
            kHead + "events:\n  - {at: 0.5, set_point: [0, 0], select: {law: pd_gravity}}\n",
            {"'events[0]'", "exactly one of"}},
        Bad{"event_late",
            kHead + "events:\n  - {at: 5, set_point: [0, 0]}\n",
            {"'events[0].at'", "after the scenario's duration"}},
        Bad{"event_key",
            kHead + "events:\n  - {when: 0.5, set_point: [0, 0]}\n",
            {"'events[0].when'", "unknown key"}},
        Bad{"event_law",
            kHead + "events:\n  - {at: 0.5, select: {law: nope}}\n",
            {"'events[0].select.law'", "unknown law"}},
        Bad{"event_gain",
            kHead + "events:\n  - {at: 0.5, select: {law: computed_torque, gains: {kp: 0}}}\n",
            {"'events[0].select.gains'", "refuses"}},
        Bad{"events_not_list", kHead + "events: {at: 1}\n", {"'events'", "must be a list"}},
        Bad{"expect_key",
            kHead + "expect: {final_err: 1}\n",
            {"'expect.final_err'", "unknown key"}},
        Bad{"expect_no_set_point",
            kHead + "expect: {final_error_below: 0.1}\n",
            {"'expect.final_error_below'", "needs a set point"}},
        Bad{"expect_swap_law",
            kHead + "expect: {swaps: [{at: 0.5, law: nope}]}\n",
            {"'expect.swaps[0].law'", "unknown law"}},
        Bad{"expect_swap_order",
            kHead + "expect: {swaps: [{at: 0.5, law: pd_gravity}, {at: 0.2, law: pd_setpoint}]}\n",
            {"'expect.swaps[1].at'", "time order"}},
        Bad{"expect_refusals",
            kHead + "expect: {max_refusals: 1.5}\n",
            {"'expect.max_refusals'", "whole number"}},
        Bad{"expect_recoverable_trips",
            kHead + "expect: {recoverable_watchdog_trips: 0.5}\n",
            {"'expect.recoverable_watchdog_trips'", "whole number"}},
        Bad{"planner_key", kHead + "planner: {method: rrt}\n", {"'planner.method'", "unknown key"}},
        Bad{"supervisor_planner",
            kHead + "planner: {supervisor: {planner: Dijkstra}}\n",
            {"'planner.supervisor.planner'", "unknown planner 'Dijkstra'", "RRTConnect"}},
        Bad{"supervisor_time_limit",
            kHead + "planner: {supervisor: {time_limit: 0}}\n",
            {"'planner.supervisor.time_limit'", "must be > 0"}},
        Bad{"supervisor_attempts",
            kHead + "planner: {supervisor: {max_attempts: 2.5}}\n",
            {"'planner.supervisor.max_attempts'", "whole number"}},
        Bad{"supervisor_reselects",
            kHead + "planner: {supervisor: {reselects: -1}}\n",
            {"'planner.supervisor.reselects'", ">= 0"}},
        Bad{"supervisor_reselect_period",
            kHead + "planner: {supervisor: {reselect_period: 0}}\n",
            {"'planner.supervisor.reselect_period'", "must be > 0"}},
        Bad{"knot_interval",
            kHead + "planner: {knot_interval: -1.0e-4}\n",
            {"'planner.knot_interval'", ">= 0"}},
        Bad{"supervisor_key",
            kHead + "planner: {supervisor: {handback: 1}}\n",
            {"'planner.supervisor.handback'", "unknown key"}},
        Bad{"expect_supervisor_off",
            kHead + "expect: {supervisor: [task]}\n",
            {"'expect.supervisor'", "needs a planner.supervisor section"}},
        Bad{"expect_supervisor_name",
            kHead + "planner: {supervisor: {}}\nexpect: {supervisor: [handover]}\n",
            {"'expect.supervisor[0]'", "'handover' is not task"}},
        Bad{"task_and_select",
            kHead + "events:\n  - {at: 0, task: {goal: {position: [0, 0.3, 0.6]}, terms: "
                    "[{kind: endpoint}]}, select: {law: pd_gravity}}\n",
            {"'events[0]'", "exactly one of"}},
        Bad{"task_bad_term",
            kHead + "events:\n  - {at: 0, task: {goal: {position: [0, 0.3, 0.6]}, terms: "
                    "[{kind: spring}]}}\n",
            {"'events[0].task.terms[0].kind'", "unknown term kind 'spring'"}},
        Bad{"obstacles", kHead + "obstacles: []\n", {"'obstacles'", "belong to an objective"}},
        Bad{"payload_heavy",
            kHead + "events:\n  - {at: 0.5, payload: {mass: 1.0e6}}\n",
            {"'events[0].payload.mass'", "more than 10 times"}},
        Bad{"payload_negative",
            kHead + "events:\n  - {at: 0.5, payload: {mass: -1}}\n",
            {"'events[0].payload.mass'", ">= 0"}},
        Bad{"payload_no_mass",
            kHead + "events:\n  - {at: 0.5, payload: {com: [0, 0, 0.1]}}\n",
            {"'events[0].payload.mass'", "missing"}},
        Bad{"payload_com_size",
            kHead + "events:\n  - {at: 0.5, payload: {mass: 1, com: [0, 0.1]}}\n",
            {"'events[0].payload.com'", "3 numbers"}},
        Bad{"payload_com_far",
            kHead + "events:\n  - {at: 0.5, payload: {mass: 1, com: [0, 0, 3]}}\n",
            {"'events[0].payload.com'", "at most 2 m"}},
        Bad{"payload_key",
            kHead + "events:\n  - {at: 0.5, payload: {mass: 1, where: tool}}\n",
            {"'events[0].payload.where'", "unknown key"}},
        Bad{"payload_and_set_point",
            kHead + "events:\n  - {at: 0.5, payload: {mass: 1}, set_point: [0, 0]}\n",
            {"'events[0]'", "exactly one of", "'payload'"}},
        Bad{"model_error_key",
            kHead + "controller: {model_error: {mass: 1}}\n",
            {"'controller.model_error.mass'", "unknown key"}},
        Bad{"model_error_scale",
            kHead + "controller: {model_error: {scale: 0}}\n",
            {"'controller.model_error.scale'", "> 0"}},
        Bad{"model_error_scale_big",
            kHead + "controller: {model_error: {scale: 1000}}\n",
            {"'controller.model_error.scale'", "(0, 100]"}},
        Bad{"model_error_mass",
            kHead + "controller: {model_error: {payload_mass: -0.5}}\n",
            {"'controller.model_error.payload_mass'", ">= 0"}},
        Bad{"expect_parameter_error_factor",
            kHead + "expect: {parameter_error_falls: {after: 0.5, factor: 1.5}}\n",
            {"'expect.parameter_error_falls.factor'", "< 1"}},
        Bad{"expect_parameter_error_after",
            kHead + "expect: {parameter_error_falls: {factor: 0.5}}\n",
            {"'expect.parameter_error_falls.after'", "missing"}},
        Bad{"certificate_not_a_map",
            kHead + "expect: {certificate: 0}\n",
            {"'expect.certificate'", "must be a mapping", "violations_max"}},
        Bad{"certificate_empty",
            kHead + "expect: {certificate: {}}\n",
            {"'expect.certificate'", "must be a mapping"}},
        Bad{"certificate_unknown_key",
            kHead + "expect: {certificate: {violations: 0}}\n",
            {"'expect.certificate.violations'",
             "neither violations_max, expect_violation nor a law", "pd_gravity"}},
        Bad{"certificate_negative_max",
            kHead + "expect: {certificate: {violations_max: -1}}\n",
            {"'expect.certificate.violations_max'", ">= 0"}},
        Bad{"certificate_fraction_max",
            kHead + "expect: {certificate: {violations_max: 0.5}}\n",
            {"'expect.certificate.violations_max'", "whole number"}},
        Bad{"certificate_both_rules",
            kHead + "expect: {certificate: {violations_max: 0, expect_violation: {after: 0.5}}}\n",
            {"'expect.certificate'", "not both"}},
        Bad{"certificate_law_without_rule",
            kHead + "expect: {certificate: {pd_gravity: {}}}\n",
            {"'expect.certificate.pd_gravity'", "needs violations_max"}},
        Bad{"certificate_law_not_a_map",
            kHead + "expect: {certificate: {pd_gravity: 3}}\n",
            {"'expect.certificate.pd_gravity'", "must be a mapping"}},
        Bad{"certificate_law_rule_key",
            kHead + "expect: {certificate: {pd_gravity: {max: 3}}}\n",
            {"'expect.certificate.pd_gravity.max'", "unknown key"}},
        Bad{"certificate_violation_no_after",
            kHead + "expect: {certificate: {expect_violation: {before: 0.5}}}\n",
            {"'expect.certificate.expect_violation.after'", "missing"}},
        Bad{"certificate_violation_late",
            kHead + "expect: {certificate: {expect_violation: {after: 5}}}\n",
            {"'expect.certificate.expect_violation.after'", "after the scenario's duration"}},
        Bad{"certificate_violation_before_after",
            kHead + "expect: {certificate: {expect_violation: {after: 0.5, before: 0.2}}}\n",
            {"'expect.certificate.expect_violation.before'", "is before 'after'"}},
        Bad{"certificate_violation_not_a_map",
            kHead + "expect: {certificate: {expect_violation: 0.5}}\n",
            {"'expect.certificate.expect_violation'", "{after: T}"}},
        Bad{"yaml_syntax", "robot: [planar_2link\n", {"line"}},
        Bad{"gain_key_not_a_name",
            kHead + "controller: {law: pd_gravity, gains: {[kp, kd]: 3}}\n",
            {"'controller.gains'", "not a name", "line 4"}},
        Bad{"top_key_not_a_name", kHead + "? [robot, clock]\n: 1\n", {"not a name", "line 4"}}),
    [](const ::testing::TestParamInfo<Bad>& p) { return std::string(p.param.what); });

TEST(ScenarioLoader, ADirectoryIsRefusedNamingThePath) {
  const fs::path dir = arm::test::unique_temp_path("arm_scenario_is_a_directory", ".yaml");
  fs::create_directories(dir);
  try {
    (void)load_scenario(dir.string());
    ADD_FAILURE() << "a directory was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string() + ": is a directory"), std::string::npos)
        << e.what();
  }
  fs::remove(dir);
}

TEST(ScenarioLoader, APlainNameAndAnInRangeInitialQAreKept) {
  const fs::path file = arm::test::unique_temp_path("arm_scenario_plain_name", ".yaml");
  {
    std::ofstream out(file);
    out << kHead << "name: run-2_b.v1\ninitial_q: [3.141592653589793, -1.0]\n";
  }
  const Scenario s = load_scenario(file.string());
  EXPECT_EQ(s.name, "run-2_b.v1");
  EXPECT_EQ(s.initial_q, (std::vector<double>{M_PI, -1.0}));  // on the range's edge: in it
  fs::remove(file);
}

TEST(ScenarioLoader, TheSupervisorScenarioGivesThePlannerItsTaskAndSupervisor) {
  const Scenario s = load_scenario((kScenarios / "supervisor_wall_panda.yaml").string());
  ASSERT_TRUE(s.planner.supervisor.enabled);
  EXPECT_EQ(s.planner.supervisor.planner, "RRTConnect");
  EXPECT_DOUBLE_EQ(s.planner.supervisor.handback_distance, 0.02);
  EXPECT_EQ(s.planner.supervisor.max_attempts, 3) << "the default";
  EXPECT_DOUBLE_EQ(s.planner.supervisor.tracking_hold, 0.3) << "the default";
  EXPECT_EQ(s.planner.supervisor.reselects, 5) << "the default";
  ASSERT_EQ(s.events.size(), 1U);
  EXPECT_EQ(s.events[0].kind, ScenarioEvent::Kind::kTask);
  ASSERT_NE(s.final_objective(), nullptr) << "a task's objective is the one the goal error uses";
  EXPECT_EQ(s.final_objective()->obstacles.size(), 1U);
  ASSERT_TRUE(s.expect.supervisor.has_value());
  EXPECT_EQ(*s.expect.supervisor, (std::vector<std::string>{"task", "stall_planned", "near_goal"}));
  ASSERT_TRUE(s.expect.swaps.has_value());
  ASSERT_EQ(s.expect.swaps->size(), 2U);
  EXPECT_TRUE(std::isnan(s.expect.swaps->front().at)) << "a swap without a time";
}

TEST(ScenarioLoader, KnotIntervalIsRead) {
  // tests/safety's large-trajectory scenario
  const Scenario s = load_scenario(
      (fs::path(ARM_SHARE_DIR).parent_path() / "tests/safety/large_trajectory_panda.yaml")
          .string());
  EXPECT_DOUBLE_EQ(s.planner.knot_interval, 1.0e-4);
  EXPECT_DOUBLE_EQ(s.planner.resend_period, 0.1);
}

TEST(ScenarioLoader, TheAdaptivePayloadScenarioGivesThePlantItsPayloadEvent) {
  const Scenario s = load_scenario((kScenarios / "adaptive_payload_2link.yaml").string());
  int payloads = 0;
  for (const auto& e : s.events) {
    if (e.kind != ScenarioEvent::Kind::kPayload) continue;
    ++payloads;
    EXPECT_DOUBLE_EQ(e.at, 2.0);
    EXPECT_DOUBLE_EQ(e.payload_mass, 1.0);
    EXPECT_EQ(e.payload_com, (std::vector<double>{0.0, 0.0, -0.26}));
  }
  EXPECT_EQ(payloads, 1);
  EXPECT_EQ(s.controller.law, "slotine_li");
  ASSERT_TRUE(s.expect.parameter_error_falls.has_value());
}

TEST(ScenarioLoader, ModelErrorIsRead) {
  const fs::path file = arm::test::unique_temp_path("arm_model_error_scenario", ".yaml");
  {
    std::ofstream out(file);
    out << kHead
        << "controller: {law: slotine_li, model_error: {scale: 1.5, payload_mass: 0.5, "
           "payload_com: [0, 0, -0.1]}}\n";
  }
  const Scenario s = load_scenario(file.string());
  fs::remove(file);
  EXPECT_DOUBLE_EQ(s.controller.model_error.scale, 1.5);
  EXPECT_DOUBLE_EQ(s.controller.model_error.payload_mass, 0.5);
  EXPECT_EQ(s.controller.model_error.payload_com, Eigen::Vector3d(0.0, 0.0, -0.1));
}

TEST(ScenarioLoader, LyapunovFloorIsRead) {
  const fs::path file = arm::test::unique_temp_path("arm_lyapunov_floor_scenario", ".yaml");
  {
    std::ofstream out(file);
    out << kHead << "controller: {law: slotine_li, lyapunov_floor: 1.0e-15}\n";
  }
  const Scenario s = load_scenario(file.string());
  fs::remove(file);
  EXPECT_EQ(s.controller.lyapunov_monitor.absolute_floor, 1.0e-15);  // read as written: exact
}

// controller.rest: the keys given are read exactly, the absent one keeps the default of
// RestDetectorOptions (certificate.hpp); without the section the controller's defaults stand.
TEST(ScenarioLoader, RestThresholdsAreReadAndAbsentOnesKeepTheirDefaults) {
  const fs::path file = arm::test::unique_temp_path("arm_rest_scenario", ".yaml");
  {
    std::ofstream out(file);
    out << kHead << "controller: {law: pd_gravity, rest: {speed: 2.0e-3, tolerance: 0.05}}\n";
  }
  const Scenario s = load_scenario(file.string());
  fs::remove(file);
  EXPECT_EQ(s.controller.rest.speed, 2.0e-3);
  EXPECT_EQ(s.controller.rest.tolerance, 0.05);
  EXPECT_EQ(s.controller.rest.dwell, controller::RestDetectorOptions{}.dwell);
}

TEST(ScenarioLoader, CertificateRulesAreReadForEveryLawAndByLaw) {
  const fs::path file = arm::test::unique_temp_path("arm_certificate_scenario", ".yaml");
  {
    std::ofstream out(file);
    out << kHead
        << "expect:\n  certificate:\n    violations_max: 2\n"
           "    computed_torque: {expect_violation: {after: 0.25, before: 0.75}}\n"
           "    pd_gravity: {violations_max: 0}\n";
  }
  const Scenario s = load_scenario(file.string());
  fs::remove(file);
  ASSERT_TRUE(s.expect.certificate.has_value());
  const CertificateExpectation& c = *s.expect.certificate;
  ASSERT_TRUE(c.every.has_value());
  EXPECT_EQ(c.every->violations_max, 2);
  EXPECT_FALSE(c.every->violation_after.has_value());
  ASSERT_EQ(c.laws.size(), 2U);
  EXPECT_EQ(c.laws[0].first, "computed_torque");  // file order
  EXPECT_FALSE(c.laws[0].second.violations_max.has_value());
  EXPECT_EQ(c.laws[0].second.violation_after, 0.25);  // read as written: exact
  EXPECT_EQ(c.laws[0].second.violation_before, 0.75);
  EXPECT_EQ(c.laws[0].second.key, "expect.certificate.computed_torque");
  EXPECT_EQ(c.laws[1].first, "pd_gravity");
  EXPECT_EQ(c.laws[1].second.violations_max, 0);
  EXPECT_EQ(s.expect.count(), 1 + 3) << "reaching the duration, and one check per rule";
}

TEST(ScenarioLoader, GuardIsReadWithItsDefaults) {
  const fs::path file = arm::test::unique_temp_path("arm_guard_scenario", ".yaml");
  {
    std::ofstream out(file);
    out << kHead
        << "controller: {law: computed_torque, guard: {gains: {kp: [30, 3]}, violations: 4, "
           "envelope: false}}\n";
  }
  const Scenario s = load_scenario(file.string());
  fs::remove(file);
  ASSERT_TRUE(s.controller.guard.has_value());
  EXPECT_EQ(s.controller.guard->law, "pd_gravity");  // the default
  EXPECT_EQ(s.controller.guard->violations, 4);
  EXPECT_FALSE(s.controller.guard->envelope);
  EXPECT_EQ(s.controller.guard->gains.at("kp"), (std::vector<double>{30.0, 3.0}));
  EXPECT_TRUE(std::isinf(s.controller.guard->max_torque_jump));  // default: unbounded
}

TEST(ScenarioLoader, RobotOverrideReplacesTheFilesRobot) {
  const fs::path file = arm::test::unique_temp_path("arm_scenario_override", ".yaml");
  {
    std::ofstream out(file);
    out << "plant: {motors: false}\n";  // a plant-only file, as arm-plant --robot X --scenario F
  }
  const Scenario s = load_scenario(file.string(), "", "planar_2link");
  EXPECT_EQ(s.dof(), 2);
  EXPECT_FALSE(s.plant.motors);
  EXPECT_DOUBLE_EQ(s.duration, 0.0);
  fs::remove(file);
}

TEST(ScenarioLoader, ParseGain) {
  controller::ParameterValues v;
  EXPECT_EQ(parse_gain("kp=20", v), "");
  EXPECT_EQ(parse_gain("kd[1]=0.5", v), "");
  EXPECT_EQ(v.at("kp"), std::vector<double>{20.0});
  EXPECT_NE(parse_gain("kp", v).find("not name=value"), std::string::npos);
  EXPECT_NE(parse_gain("kp=x", v).find("not a number"), std::string::npos);
}

TEST(ScenarioLoader, ParseGainRefusesNonFiniteValues) {
  controller::ParameterValues v;
  for (const char* text : {"kp=nan", "kp=inf", "kp=-inf", "kp=1e999"})
    EXPECT_NE(parse_gain(text, v).find("not a finite number"), std::string::npos) << text;
  EXPECT_TRUE(v.empty());
}

}  // namespace
}  // namespace arm::launch
