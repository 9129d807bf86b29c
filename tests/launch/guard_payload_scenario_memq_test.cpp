// The certificate guard on the bus, in one process (memq://): launch/scenarios/
// guard_payload_2link.yaml, computed torque holding the 2-link arm, an unmodelled 1 kg payload
// at t = 1 s. The payload makes the law's certificate CERT_VIOLATED; after 10 consecutive
// violated reports the controller swaps to PD plus gravity holding the position of that state,
// CONTROLLER_STATUS says GUARD_TRIPPED and why, the commands never go back to computed torque,
// and the arm stays near the held position. The same run without the guard lets the arm sag
// ten times as far.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm/messages/decode.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "memq_scenario.hpp"

namespace arm::launch {
namespace {

using arm_msgs::arm_command_t;
using arm_msgs::arm_state_t;
using arm_msgs::controller_status_t;
using arm_msgs::lyapunov_report_t;

template <typename T>
struct Recorder {
  std::vector<T> all;
  void on(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    auto m = messages::decode<T>(rbuf->data, static_cast<int>(rbuf->data_size));
    ASSERT_TRUE(m.has_value());
    all.push_back(*m);
  }
};

struct Recorded {
  Recorder<arm_state_t> states;
  Recorder<arm_command_t> commands;
  Recorder<controller_status_t> statuses;
  Recorder<lyapunov_report_t> reports;
  double payload_at = 0.0;
  std::int64_t swaps = 0;
};

template <typename T>
void record(testing::MemqScenario& run, const char* name, Recorder<T>& r) {
  run.lcm().subscribe(run.channel(name), &Recorder<T>::on, &r);
}

void run_scenario(Recorded& out, bool guarded) {
  testing::MemqScenario run("guard_payload_2link.yaml", testing::MemqScenario::Planner::kNone,
                            [&](Scenario& s) {
                              if (!guarded) s.controller.guard.reset();
                            });
  ASSERT_EQ(run.plant_options().payloads.size(), 1U);
  out.payload_at = run.plant_options().payloads[0].at;
  record(run, "ARM_STATE", out.states);
  record(run, "ARM_COMMAND", out.commands);
  record(run, "CONTROLLER_STATUS", out.statuses);
  record(run, "LYAPUNOV", out.reports);
  ASSERT_EQ(run.run(), 0);
  out.swaps = run.controller().law_switch().num_swaps();
}

double t_of(std::int64_t utime) { return static_cast<double>(utime) * 1e-6; }

// DISABLED on the merged certificate judgement (controller: certificates follow the robot model):
// the plant announces its payload on PLANT_PAYLOAD, so computed torque now reports
// CERT_NO_CERTIFICATE, not CERT_VIOLATED, and the guard does not trip. Its scenario waits in
// tests/launch/guard_payload_2link.yaml (MemqScenario reads launch/scenarios) for a trigger the
// judgement calls a violation.
TEST(GuardPayloadScenario, DISABLED_AViolatedCertificateTripsTheGuardWhichHoldsTheArmAndSaysWhy) {
  Recorded g;
  run_scenario(g, /*guarded=*/true);
  ASSERT_FALSE(HasFailure());
  ASSERT_FALSE(g.states.all.empty());

  // The certificate: certified at rest before the payload, violated after it.
  int violated_before = 0, violated_after = 0;
  for (const auto& r : g.reports.all) {
    if (r.status != lyapunov_report_t::CERT_VIOLATED) continue;
    (t_of(r.utime) < g.payload_at ? violated_before : violated_after)++;
  }
  EXPECT_EQ(violated_before, 0);
  EXPECT_GE(violated_after, 10) << "the payload must violate computed torque's certificate";

  // The status: guard watching first, then tripped, with the reason and the held position.
  ASSERT_FALSE(g.statuses.all.empty());
  EXPECT_EQ(g.statuses.all.front().guard_state, controller_status_t::GUARD_WATCHING);
  EXPECT_EQ(g.statuses.all.front().guard_law, "pd_gravity");
  const auto tripped = std::find_if(
      g.statuses.all.begin(), g.statuses.all.end(),
      [](const auto& s) { return s.guard_state == controller_status_t::GUARD_TRIPPED; });
  ASSERT_NE(tripped, g.statuses.all.end()) << "no CONTROLLER_STATUS says the guard tripped";
  const double t_trip = t_of(tripped->guard_trip_utime);
  std::printf("guard tripped at t = %.4f s (payload at %.1f s): %s\n", t_trip, g.payload_at,
              tripped->guard_reason.c_str());
  EXPECT_GT(t_trip, g.payload_at);
  // 10 consecutive violated reports after the first ones the payload causes: within 0.2 s of it
  // (a generous bound on the sag's start; lockstep, so the run repeats exactly).
  EXPECT_LT(t_trip, g.payload_at + 0.2);
  EXPECT_NE(tripped->guard_reason.find("computed_torque"), std::string::npos);
  EXPECT_NE(tripped->guard_reason.find("10 consecutive"), std::string::npos);
  EXPECT_NE(tripped->guard_reason.find("CERT_VIOLATED"), std::string::npos);
  ASSERT_EQ(tripped->guard_num_joints, 2);
  // Every later status still says tripped, with the same reason and hold (latched).
  for (auto it = tripped; it != g.statuses.all.end(); ++it) {
    EXPECT_EQ(it->guard_state, controller_status_t::GUARD_TRIPPED);
    EXPECT_EQ(it->guard_reason, tripped->guard_reason);
    EXPECT_EQ(it->guard_hold_q, tripped->guard_hold_q);
  }
  EXPECT_EQ(g.statuses.all.back().active_law, "pd_gravity");
  EXPECT_EQ(g.statuses.all.back().lifecycle_state, controller_status_t::STATE_ACTIVE);

  // The held q is the q of the state whose report tripped the guard (exact: copied).
  const auto at_trip = std::find_if(g.states.all.begin(), g.states.all.end(), [&](const auto& s) {
    return s.utime == tripped->guard_trip_utime;
  });
  ASSERT_NE(at_trip, g.states.all.end());
  const Eigen::Vector2d hold(tripped->guard_hold_q[0], tripped->guard_hold_q[1]);
  EXPECT_EQ(hold, Eigen::Vector2d(at_trip->q[0], at_trip->q[1]));

  // The commands: computed torque until the trip, PD plus gravity from the next cycle on, and
  // never computed torque again (no swap back). Two activations in all.
  double first_guard_cmd = -1.0;
  bool back = false;
  for (const auto& c : g.commands.all) {
    const double t = t_of(c.utime);
    if (c.law_name == "pd_gravity" && first_guard_cmd < 0.0) first_guard_cmd = t;
    if (first_guard_cmd >= 0.0 && c.law_name != "pd_gravity") back = true;
  }
  EXPECT_GT(first_guard_cmd, t_trip);
  EXPECT_LE(first_guard_cmd, t_trip + 0.0015) << "the swap is at the next cycle boundary";
  EXPECT_FALSE(back) << "the guard swapped back, or another law ran after it";
  EXPECT_EQ(g.swaps, 2);
  // The LYAPUNOV reports of the guard law name the held position as q_d.
  const auto& last = g.reports.all.back();
  EXPECT_EQ(last.law_name, "pd_gravity");
  ASSERT_EQ(last.num_joints, 2);
  EXPECT_EQ(Eigen::Vector2d(last.q_desired[0], last.q_desired[1]), hold);

  // Held: after the trip the arm stays within 0.15 rad of the held q (the guard gains' static
  // offset for the unmodelled gravity, K1^-1 dk, is 0.02 / 0.09 rad; the transient adds a few
  // hundredths) and comes to rest (|q'| < 1e-2 rad/s at the end).
  double max_dev = 0.0;
  for (const auto& s : g.states.all) {
    if (t_of(s.utime) < t_trip) continue;
    max_dev = std::max(max_dev, (Eigen::Vector2d(s.q[0], s.q[1]) - hold).cwiseAbs().maxCoeff());
  }
  const auto& end = g.states.all.back();
  const double end_speed = Eigen::Vector2d(end.qd[0], end.qd[1]).norm();
  std::printf("guarded: max |q - q_hold| after the trip %.4f rad, final |q'| %.2e rad/s\n", max_dev,
              end_speed);
  EXPECT_LT(max_dev, 0.15);
  // The torque stays below the elbow's 15 N m limit, as the scenario's expect: says.
  double peak = 0.0;
  for (const auto& s : g.states.all) {
    peak = std::max({peak, std::abs(s.tau_applied[0]), std::abs(s.tau_applied[1])});
  }
  std::printf("guarded: peak |tau_applied| %.2f N m\n", peak);
  EXPECT_LT(peak, 15.0);
  EXPECT_LT(end_speed, 1e-2);

  // Unguarded, the same run lets the arm sag much further: more than 0.3 rad from the set point
  // after the payload (0.63 measured; computed torque's elbow stiffness is M-hat_22 Kp_2 = 0.66
  // N m/rad against 2.5 N m of unmodelled gravity), so the guard, not the scenario, holds the arm.
  Recorded u;
  run_scenario(u, /*guarded=*/false);
  ASSERT_FALSE(HasFailure());
  double fall = 0.0;
  for (const auto& s : u.states.all) {
    fall = std::max(
        fall, (Eigen::Vector2d(s.q[0], s.q[1]) - Eigen::Vector2d(0.3, 0.5)).cwiseAbs().maxCoeff());
  }
  std::printf("unguarded: max |q - q_set| %.3f rad, status guard state %d\n", fall,
              u.statuses.all.back().guard_state);
  EXPECT_GT(fall, 0.3);
  EXPECT_EQ(u.statuses.all.back().guard_state, controller_status_t::GUARD_OFF);
  EXPECT_EQ(u.swaps, 1);
}

}  // namespace
}  // namespace arm::launch
