// The expect: key recoverable_watchdog_trips (launch/sim/run_report.cpp): a hand-written log of a
// realtime run in which the plant's watchdog tripped once (states 8 to 11 in the fallback) and
// the plant refused one late command by the re-arm rule; the Lyapunov reports on the fallback
// states rise and are not certified (the law is not in force there). Without the key the refusal
// and the reports fail max_refusals, lyapunov_non_increasing and certified; with it they pass,
// and the trip check itself fails when there are more trips than allowed or the run ends in the
// fallback. A refusal of another kind still counts. Exact: every number is chosen here.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "log_event.hpp"
#include "run_report.hpp"
#include "temp_path.hpp"

namespace arm::launch {
namespace {

namespace fs = std::filesystem;
using arm_msgs::arm_state_t;
using arm_msgs::lyapunov_report_t;
using arm_msgs::refusal_t;

constexpr std::int64_t kPlant = 77;
constexpr std::int64_t kController = 88;
constexpr int kStates = 20;  // 1 ms apart: 0 to 19 ms

struct LogSpec {
  bool end_in_fallback = false;  // states 18 and 19 in a second trip's fallback
  int refusal_code = refusal_t::REASON_NOT_ALLOWED;
  std::string refusal_field = "armed";
  std::string refusal_reason = "the plant is in its fallback since state 8";
};

std::string write_log(const LogSpec& spec) {
  const std::string path = arm::test::unique_temp_path("arm_run_report_trip_test", ".lcm").string();
  lcm::LogFile log(path, "w");
  EXPECT_TRUE(log.good());
  int event = 0;
  for (int k = 0; k < kStates; ++k) {
    const bool trip = k >= 8 && k <= 11;
    const bool second = spec.end_in_fallback && k >= 18;
    arm_state_t s{};
    s.utime = 1'700'000'000'000'000 + k * 1000;
    s.sender_id = kPlant;
    s.seq = k;
    s.sim_utime = k * 1000;
    s.step_count = k;
    // state 0: the fallback at start, before the first command (no trip)
    s.arm_flags = (k == 0 || trip || second) ? arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK : 0;
    s.num_watchdog_trips = k < 8 ? 0 : (second ? 2 : 1);
    s.num_joints = 2;
    s.joint_names = {"joint1", "joint2"};
    for (auto* v : {&s.q, &s.qd, &s.motor_q, &s.motor_qd, &s.tau_measured, &s.tau_applied,
                    &s.voltage_applied, &s.motor_current}) {
      v->assign(2, 0.0);
    }
    s.joint_flags.assign(2, 0);
    arm::test::write_log_event(log, event++, "planar_2link/ARM_STATE", s);
    if (k == 0) continue;
    lyapunov_report_t l{};
    l.utime = s.utime;
    l.sender_id = kController;
    l.seq = k - 1;
    l.law_name = "pd_gravity";
    l.state_seq = k;
    l.v_unit = std::string(1, 'J');  // (GCC 12's -Wrestrict misfires on = "J" at -O3)
    // V falls by 0.1 J a step under the law and rises while the fallback holds the arm
    l.v = (trip || second) ? 10.0 + 0.5 * k : 10.0 - 0.1 * k;
    l.vdot_measured = -1.0;  // finite: continuous with the previous report
    l.status = lyapunov_report_t::CERT_CERTIFIED;
    if (trip || second) l.status = lyapunov_report_t::CERT_VIOLATED;
    arm::test::write_log_event(log, event++, "planar_2link/LYAPUNOV", l);
    if (k == 9) {  // a command computed from state 7, before the fallback
      refusal_t r{};
      r.utime = s.utime;
      r.sender_id = kPlant;
      r.seq = 0;
      r.node_name = "arm-plant";
      r.channel = "planar_2link/ARM_COMMAND";
      r.type_name = "arm_command_t";
      r.offending_sender_id = kController;
      r.offending_seq = 7;
      r.field = spec.refusal_field;
      r.reason_code = spec.refusal_code;
      r.reason = spec.refusal_reason;
      r.num_refused = 1;
      arm::test::write_log_event(log, event++, "planar_2link/REFUSAL", r);
    }
  }
  return path;
}

Scenario scenario(const std::string& recoverable) {
  const fs::path file = arm::test::unique_temp_path("arm_run_report_trip_test", ".yaml");
  {
    std::ofstream out(file);
    out << "robot: planar_2link\nclock: realtime\nduration: 0.019\ninitial_q: [0, 0]\n"
           "expect:\n  max_refusals: 0\n"
           "  lyapunov_non_increasing: {from: 0.0, tolerance: 1.0e-6}\n"
           "  certified: {from: 0.0}\n"
        << recoverable;
  }
  Scenario s = load_scenario(file.string());
  fs::remove(file);
  return s;
}

// name prefix -> passed
std::map<std::string, bool> outcome(const Scenario& s, const LogSpec& spec = {}) {
  const std::string log = write_log(spec);
  const RunReport r = read_run(s, log);
  fs::remove(log);
  std::map<std::string, bool> out;
  for (const CheckResult& c : check_expectations(s, r)) {
    out[c.name.substr(0, c.name.find(' '))] = c.pass;
    if (!c.pass) std::cout << "  failed: " << c.name << ": " << c.detail << "\n";
  }
  return out;
}

TEST(RunReportWatchdogTrip, WithoutTheKeyTheTripsRefusalAndReportsFail) {
  const auto o = outcome(scenario(""));
  EXPECT_FALSE(o.at("max_refusals"));
  EXPECT_FALSE(o.at("lyapunov_non_increasing"));
  EXPECT_FALSE(o.at("certified"));
  EXPECT_EQ(o.count("recoverable_watchdog_trips"), 0U);
}

TEST(RunReportWatchdogTrip, OneRecoverableTripIsAcceptedWhenLeftByARearm) {
  const auto o = outcome(scenario("  recoverable_watchdog_trips: 1\n"));
  EXPECT_TRUE(o.at("the"));  // the run reached its duration
  EXPECT_TRUE(o.at("max_refusals"));
  EXPECT_TRUE(o.at("lyapunov_non_increasing"));
  EXPECT_TRUE(o.at("certified"));
  EXPECT_TRUE(o.at("recoverable_watchdog_trips"));
}

TEST(RunReportWatchdogTrip, MoreTripsThanAllowedFail) {
  const auto o = outcome(scenario("  recoverable_watchdog_trips: 0\n"));
  EXPECT_FALSE(o.at("recoverable_watchdog_trips"));
}

TEST(RunReportWatchdogTrip, ARunThatEndsInTheFallbackFails) {
  LogSpec spec;
  spec.end_in_fallback = true;
  const auto o = outcome(scenario("  recoverable_watchdog_trips: 2\n"), spec);
  EXPECT_FALSE(o.at("recoverable_watchdog_trips"));
}

TEST(RunReportWatchdogTrip, ARefusalOfAnotherRuleStillCounts) {
  LogSpec spec;
  spec.refusal_code = refusal_t::REASON_STALE;
  spec.refusal_field = "seq";
  const auto o = outcome(scenario("  recoverable_watchdog_trips: 1\n"), spec);
  EXPECT_FALSE(o.at("max_refusals"));
  EXPECT_TRUE(o.at("recoverable_watchdog_trips"));
}

// The plant's refusal of a late command (--max-command-age: REASON_STALE on state_seq) is what
// the stall before a trip does to the commands in flight, so with recoverable trips allowed it is
// not counted either; without the key it is.
TEST(RunReportWatchdogTrip, ALateCommandRefusalIsTheStallsAndNotCountedWithTheKey) {
  LogSpec spec;
  spec.refusal_code = refusal_t::REASON_STALE;
  spec.refusal_field = "state_seq";
  spec.refusal_reason =
      "a late command: state 7 was published more than 0.020 s ago (--max-command-age)";
  EXPECT_TRUE(outcome(scenario("  recoverable_watchdog_trips: 1\n"), spec).at("max_refusals"));
  EXPECT_FALSE(outcome(scenario(""), spec).at("max_refusals"));
}

}  // namespace
}  // namespace arm::launch
