// The certificate guard on the bus, in one process (memq://):
// tests/launch/guard_payload_2link.yaml, computed torque holding the 2-link arm at its set point,
// while the plant's arm carries 1 kg at the tool (0.26 m down link 2) that nobody announces: the
// controller holds the robot file's model and PLANT_PAYLOAD says no payload, so the law's
// hypotheses look intact. The arm starts to sag: V rises against V' = -e'^T Kd e' and LYAPUNOV says
// CERT_VIOLATED 3 ms in; after 10 consecutive violated reports the controller swaps to PD plus
// gravity holding the position of that state, CONTROLLER_STATUS says GUARD_TRIPPED and why, the
// commands never go back to computed torque, and the arm stays near the held position. Without the
// guard the arm swings down, comes to rest 0.47 rad from its set point, and from then on every
// report is CERT_VIOLATED by the rest rule (Theorem 3: the only rest is q_d), none certified.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm/messages/decode.hpp"
#include "arm/model/parameters.hpp"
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
  std::int64_t swaps = 0;
};

template <typename T>
void record(testing::MemqScenario& run, const char* name, Recorder<T>& r) {
  run.lcm().subscribe(run.channel(name), &Recorder<T>::on, &r);
}

// The payload only the plant's arm carries [kg], [m] in link 2's frame: the tool of the 2-link.
constexpr double kPayloadMass = 1.0;
const Eigen::Vector3d kPayloadCom(0.0, 0.0, -0.26);

void run_scenario(Recorded& out, bool guarded, double duration = 0.0) {
  const std::string file = (std::filesystem::path(ARM_SHARE_DIR) / ".." / "tests" / "launch" /
                            "guard_payload_2link.yaml")
                               .string();
  testing::MemqScenario run(
      file, testing::MemqScenario::Planner::kNone,
      [&](Scenario& s) {
        if (!guarded) s.controller.guard.reset();
        if (duration > 0.0) s.duration = duration;
      },
      [](model::RobotDescription& robot) {
        robot.model =
            model::with_point_mass(robot.model, robot.model.dof() - 1, kPayloadMass, kPayloadCom);
      });
  ASSERT_TRUE(run.plant_options().payloads.empty()) << "the payload must not be announced";
  record(run, "ARM_STATE", out.states);
  record(run, "ARM_COMMAND", out.commands);
  record(run, "CONTROLLER_STATUS", out.statuses);
  record(run, "LYAPUNOV", out.reports);
  ASSERT_EQ(run.run(), 0);
  out.swaps = run.controller().law_switch().num_swaps();
}

double t_of(std::int64_t utime) { return static_cast<double>(utime) * 1e-6; }

const Eigen::Vector2d kSetPoint(0.3, 0.5);  // [rad] the scenario's set point and initial q

bool rest_violation(const lyapunov_report_t& r) {
  return r.status == lyapunov_report_t::CERT_VIOLATED &&
         r.reason.find("at rest away from its set point") != std::string::npos;
}

TEST(GuardPayloadScenario, AnUnannouncedPayloadViolatesTheCertificateTripsTheGuardWhichHolds) {
  Recorded g;
  run_scenario(g, /*guarded=*/true);
  ASSERT_FALSE(HasFailure());
  ASSERT_FALSE(g.states.all.empty());
  ASSERT_FALSE(g.reports.all.empty());

  // The certificate: after the first cycle (whose state precedes any command, the plant's
  // watchdog fallback, no certificate) computed torque's reports are never CERT_NO_CERTIFICATE
  // (the controller is not told of the payload). The first violation is the monitor's: V rises
  // from 0 while the arm starts to sag, against V' = -e'^T Kd e' <= 0 (rule 3 of
  // judge_certificate), a few cycles after the start; the rest rule speaks later, in the
  // unguarded run below.
  int no_cert = 0;
  const lyapunov_report_t* first_violation = nullptr;
  for (const auto& r : g.reports.all) {
    if (r.law_name != "computed_torque" || r.utime == 0) continue;
    if (r.status == lyapunov_report_t::CERT_NO_CERTIFICATE) ++no_cert;
    if (r.status == lyapunov_report_t::CERT_VIOLATED && first_violation == nullptr) {
      first_violation = &r;
    }
  }
  EXPECT_EQ(no_cert, 0);
  ASSERT_NE(first_violation, nullptr) << "the sag must violate computed torque's certificate";
  const double t_first = t_of(first_violation->utime);
  std::printf("first violation at t = %.4f s: %s\n", t_first, first_violation->reason.c_str());
  EXPECT_NE(first_violation->reason.find("V' measured"), std::string::npos)
      << first_violation->reason;
  // Within 10 ms of the start (3 ms measured; the monitor needs 3 consecutive cycles).
  EXPECT_LT(t_first, 0.010);

  // The status: guard watching first, then tripped, with the reason and the held position.
  ASSERT_FALSE(g.statuses.all.empty());
  EXPECT_EQ(g.statuses.all.front().guard_state, controller_status_t::GUARD_WATCHING);
  EXPECT_EQ(g.statuses.all.front().guard_law, "pd_gravity");
  const auto tripped = std::find_if(
      g.statuses.all.begin(), g.statuses.all.end(),
      [](const auto& s) { return s.guard_state == controller_status_t::GUARD_TRIPPED; });
  ASSERT_NE(tripped, g.statuses.all.end()) << "no CONTROLLER_STATUS says the guard tripped";
  const double t_trip = t_of(tripped->guard_trip_utime);
  std::printf("guard tripped at t = %.4f s: %s\n", t_trip, tripped->guard_reason.c_str());
  // 10 consecutive violated reports at one report per 1 ms cycle: the 10th is 9 ms after the
  // first (exact in lockstep; 1e-6 s covers the microsecond stamps).
  EXPECT_NEAR(t_trip, t_first + 0.009, 1e-6);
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
  // The arm was held where it had sagged to in 12 ms: a few milliradians from q_d (2.0e-3 rad
  // measured; 1e-2 rad is the rest rule's tolerance, far below the unguarded sag).
  std::printf("held q (%.4f, %.4f) rad, |q_hold - q_d| %.4f rad\n", hold[0], hold[1],
              (hold - kSetPoint).norm());
  EXPECT_LT((hold - kSetPoint).norm(), 1e-2);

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
  // offset for the unmodelled gravity, K1^-1 dk, is 0.02 / 0.09 rad; the swap's transient adds a
  // few hundredths) and comes to rest (|q'| < 1e-2 rad/s at the end, the scenario's expect:).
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
  EXPECT_LT(end_speed, 1e-2);
  // The torque stays below the elbow's 15 N m limit, as the scenario's expect: says.
  double peak = 0.0;
  for (const auto& s : g.states.all) {
    peak = std::max({peak, std::abs(s.tau_applied[0]), std::abs(s.tau_applied[1])});
  }
  std::printf("guarded: peak |tau_applied| %.2f N m\n", peak);
  EXPECT_LT(peak, 15.0);

  // Unguarded (the negative control), the run stays sagged: more than 0.3 rad from the set
  // point at the end (0.467 measured) (computed torque's elbow stiffness M-hat_22 Kp_2 = 0.66 N
  // m/rad against 2.5 N m of unmodelled gravity), and once the rest rule has spoken no report is
  // certified again: the guard, not the scenario, holds the arm.
  Recorded u;
  // 6 s: the unguarded arm swings about its sagged rest (its elbow's M-hat_22 / M_22 is 1/11, so
  // the loop rings at ~3 rad/s with zeta ~0.3; V' > 0 on each rising half swing is violated,
  // certified in between) and comes to rest at 4.3 s, the 0.5 s dwell included.
  run_scenario(u, /*guarded=*/false, /*duration=*/6.0);
  ASSERT_FALSE(HasFailure());
  const auto& u_end = u.states.all.back();
  const double sag = (Eigen::Vector2d(u_end.q[0], u_end.q[1]) - kSetPoint).cwiseAbs().maxCoeff();
  const auto u_first = std::find_if(u.reports.all.begin(), u.reports.all.end(), rest_violation);
  ASSERT_NE(u_first, u.reports.all.end()) << "unguarded, the rest rule never spoke";
  // At least 1 s of rest reports (1.7 s measured): the rule keeps speaking while the arm rests.
  EXPECT_GE(u.reports.all.end() - u_first, 1000);
  int u_certified = 0, u_violated = 0;
  for (auto it = u_first; it != u.reports.all.end(); ++it) {
    if (it->status == lyapunov_report_t::CERT_CERTIFIED) ++u_certified;
    if (it->status == lyapunov_report_t::CERT_VIOLATED) ++u_violated;
  }
  std::printf(
      "unguarded: final |q - q_set| %.3f rad; from t = %.4f s on %d violated, %d certified of %zu "
      "reports; guard state %d\n",
      sag, t_of(u_first->utime), u_violated, u_certified,
      static_cast<std::size_t>(u.reports.all.end() - u_first), u.statuses.all.back().guard_state);
  EXPECT_GT(sag, 0.3);
  EXPECT_EQ(u_certified, 0);
  EXPECT_EQ(u_violated, u.reports.all.end() - u_first) << "every report after the rest is violated";
  EXPECT_EQ(u.reports.all.back().law_name, "computed_torque");
  EXPECT_EQ(u.statuses.all.back().guard_state, controller_status_t::GUARD_OFF);
  EXPECT_EQ(u.swaps, 1);
}

}  // namespace
}  // namespace arm::launch
