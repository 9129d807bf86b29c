// The expect: key swaps in realtime (launch/sim/run_report.cpp): armctl select --at converts the
// requested sim time into the state clock (wall time) once, when it sends, so a plant that then
// falls behind real time and skips ahead reaches that instant at an earlier sim time, by what it
// lost. A hand-written realtime log: 40 states 1 ms apart, the law changes at state 25, and the
// request was for 30 ms with a window of 1 ms. Without a lag the swap is 5 ms early and fails;
// when the states' wall clock jumped 5 ms ahead of sim time at state 10 it passes, and a lag of
// 2 ms does not excuse a 5 ms early swap. Exact: every number is chosen here.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "log_event.hpp"
#include "run_report.hpp"
#include "temp_path.hpp"

namespace arm::launch {
namespace {

namespace fs = std::filesystem;
using arm_msgs::arm_state_t;
using arm_msgs::lyapunov_report_t;

constexpr int kStates = 40;     // 1 ms apart: 0 to 39 ms
constexpr int kSwapState = 25;  // the first state the new law answers

// A log whose states' wall clock runs `lag_us` ahead of sim time from state 10 on.
std::string write_log(std::int64_t lag_us) {
  const std::string path = arm::test::unique_temp_path("arm_run_report_swap_lag", ".lcm").string();
  lcm::LogFile log(path, "w");
  EXPECT_TRUE(log.good());
  int event = 0;
  for (int k = 0; k < kStates; ++k) {
    arm_state_t s{};
    s.sim_utime = k * 1000;
    s.utime = 1'700'000'000'000'000 + s.sim_utime + (k >= 10 ? lag_us : 0);
    s.sender_id = 77;
    s.seq = k;
    s.step_count = k;
    s.num_joints = 2;
    s.joint_names = {"joint1", "joint2"};
    for (auto* v : {&s.q, &s.qd, &s.motor_q, &s.motor_qd, &s.tau_measured, &s.tau_applied,
                    &s.voltage_applied, &s.motor_current})
      v->assign(2, 0.0);
    s.joint_flags.assign(2, 0);
    arm::test::write_log_event(log, event++, "planar_2link/ARM_STATE", s);
    lyapunov_report_t l{};
    l.utime = s.utime;
    l.sender_id = 88;
    l.seq = k;
    l.law_name = k < kSwapState ? "pd_gravity" : "computed_torque";
    l.state_seq = k;
    l.v_unit = std::string(1, 'J');  // (GCC 12's -Wrestrict misfires on = "J" at -O3)
    l.v = 1.0;
    l.vdot_measured = std::numeric_limits<double>::quiet_NaN();
    l.status = lyapunov_report_t::CERT_CERTIFIED;
    arm::test::write_log_event(log, event++, "planar_2link/LYAPUNOV", l);
  }
  return path;
}

bool swap_check_passes(std::int64_t lag_us) {
  const fs::path file = arm::test::unique_temp_path("arm_run_report_swap_lag", ".yaml");
  {
    std::ofstream out(file);
    out << "robot: planar_2link\nclock: realtime\nduration: 0.039\ninitial_q: [0, 0]\n"
           "expect:\n  swaps: [{at: 0.030, law: computed_torque}]\n  swap_window: 0.001\n";
  }
  const Scenario s = load_scenario(file.string());
  fs::remove(file);
  const std::string log = write_log(lag_us);
  const RunReport r = read_run(s, log);
  fs::remove(log);
  for (const CheckResult& c : check_expectations(s, r)) {
    if (c.name.rfind("swaps", 0) != 0) continue;
    std::cout << "  " << (c.pass ? "pass" : "FAIL") << ": " << c.name << ": " << c.detail << "\n";
    return c.pass;
  }
  ADD_FAILURE() << "no swaps check";
  return false;
}

TEST(RunReportSwapLag, ASwapEarlierThanItsWindowFailsWhenThePlantKeptUp) {
  EXPECT_FALSE(swap_check_passes(0));
}

TEST(RunReportSwapLag, ASwapEarlierByWhatThePlantFellBehindPasses) {
  EXPECT_TRUE(swap_check_passes(5000));
}

TEST(RunReportSwapLag, ALagSmallerThanTheEarlinessDoesNotExcuseIt) {
  EXPECT_FALSE(swap_check_passes(2000));
}

}  // namespace
}  // namespace arm::launch
