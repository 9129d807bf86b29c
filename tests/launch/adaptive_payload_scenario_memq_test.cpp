// The adaptive payload scenario (launch/scenarios/adaptive_payload_2link.yaml) in one process:
// plant and controller nodes on memq://, built from the scenario as arm-sim builds them. Issue
// 9's bus test: the controller publishes the active adaptive law's estimate on
// PARAMETER_ESTIMATE at the status rate; the plant applies the scenario's payload event at its
// sim time and announces it on PLANT_PAYLOAD; the truth in the estimates switches to the robot
// file's model plus that payload, the error norm jumps, and the running Slotine-Li adaptation
// brings it down again.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm/messages/decode.hpp"
#include "arm/model/parameters.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/parameter_estimate_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "memq_scenario.hpp"
#include "parameter_estimate_wire.hpp"

namespace arm::launch {
namespace {

using arm_msgs::lyapunov_report_t;
using arm_msgs::parameter_estimate_t;

template <typename T>
struct Recorder {
  std::vector<T> all;
  void on(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    auto m = messages::decode<T>(rbuf->data, static_cast<int>(rbuf->data_size));
    ASSERT_TRUE(m.has_value());
    all.push_back(*m);
  }
};

double t_of(const parameter_estimate_t& m) { return static_cast<double>(m.utime) * 1e-6; }

TEST(AdaptivePayloadScenario, TheErrorNormOnTheBusRisesWithThePayloadAndFallsAgain) {
  testing::MemqScenario run("adaptive_payload_2link.yaml");
  const Scenario& s = run.scenario();
  ASSERT_EQ(run.plant_options().payloads.size(), 1U);
  const double t_payload = run.plant_options().payloads[0].at;
  Recorder<parameter_estimate_t> estimates;
  Recorder<arm_msgs::plant_payload_t> payloads;
  run.lcm().subscribe(run.channel("PARAMETER_ESTIMATE"), &Recorder<parameter_estimate_t>::on,
                      &estimates);
  run.lcm().subscribe(run.channel("PLANT_PAYLOAD"), &Recorder<arm_msgs::plant_payload_t>::on,
                      &payloads);
  Recorder<lyapunov_report_t> reports;
  run.lcm().subscribe(run.channel("LYAPUNOV"), &Recorder<lyapunov_report_t>::on, &reports);
  ASSERT_EQ(run.run(), 0);

  // At the status rate (every 0.05 s of sim time, plus one at the first state), for the whole run.
  const double period = s.controller.status_period;
  ASSERT_GE(estimates.all.size(), static_cast<std::size_t>(s.duration / period));
  const model::Model& robot = s.robot_description.model;
  const model::Model loaded =
      model::with_point_mass(robot, robot.dof() - 1, 1.0, Eigen::Vector3d(0.0, 0.0, -0.26));
  const Eigen::VectorXd p_robot = model::parameters(robot), p_loaded = model::parameters(loaded);
  double before = 0.0, peak = 0.0, peak_t = 0.0, first_after = -1.0;
  for (const auto& m : estimates.all) {
    ASSERT_FALSE(controller::parameter_estimate_problem(m))
        << *controller::parameter_estimate_problem(m);
    ASSERT_EQ(m.law_name, "slotine_li");
    ASSERT_EQ(m.num_entries, 20);
    ASSERT_TRUE(m.has_error_norm);
    // The truth is the robot file's model until the payload is announced, then with the payload
    // (tolerance 1e-12: parameters -> inertial -> parameters round-off).
    const Eigen::Map<const Eigen::VectorXd> truth(m.truth.data(), m.num_entries);
    const bool after = t_of(m) > t_payload;
    EXPECT_LT((truth - (after ? p_loaded : p_robot)).norm(), 1e-12) << "t = " << t_of(m);
    EXPECT_EQ(m.payload_mass, after ? 1.0 : 0.0) << "t = " << t_of(m);
    if (!after) before = std::max(before, m.error_norm);
    if (after && first_after < 0.0) first_after = m.error_norm;
    if (after && m.error_norm > peak) {
      peak = m.error_norm;
      peak_t = t_of(m);
    }
  }
  const double last = estimates.all.back().error_norm;
  // The payload's share of p (link 2: m + 1, m cz - 0.26, Ixx and Iyy + 0.0676) is |dp| = 1.038.
  const double jump = (p_loaded - p_robot).norm();
  std::printf(
      "error norm: max before the payload %.3g, first after %.4f, peak %.4f at t = %.2f s, "
      "final %.4f (|dp| = %.4f)\n",
      before, first_after, peak, peak_t, last, jump);
  // Before: the right model holds the arm still (Bullet's and the model's gravity agree to
  // round-off), so the estimate does not move: 1e-9 is far above that and far below |dp|.
  EXPECT_LT(before, 1e-9);
  // The first report after the payload (at most one status period, 0.05 s, later): the estimate
  // has hardly moved yet, so the error is |dp| within 10 % (1.0625 measured).
  EXPECT_NEAR(first_after, jump, 0.1 * jump);
  // Falls again: at the end at most 0.3 |dp| and 0.2 of the peak (measured 0.205 = 0.197 |dp|,
  // 0.096 of the peak 2.12). With gamma = 0 it would stay at |dp|: the check can fail.
  EXPECT_LT(last, 0.3 * jump);
  EXPECT_LT(last, 0.2 * peak);

  // The plant announced no payload, then 1 kg from the event's time.
  ASSERT_GE(payloads.all.size(), 2U);
  EXPECT_EQ(payloads.all.front().mass, 0.0);
  EXPECT_EQ(payloads.all.back().mass, 1.0);
  EXPECT_EQ(payloads.all.back().sim_utime,
            static_cast<std::int64_t>(std::llround(t_payload * 1e6)));
  EXPECT_EQ(run.controller().counters().estimates_sent,
            static_cast<std::int64_t>(estimates.all.size()));
  // At rest before the payload (the arm starts at its set point with the right model) V is
  // rounding noise (1.2e-31 J at most, measured), far below the certificate check's absolute
  // floor (1e-18 J): no CERT_VIOLATED report there (1997 of the 2000 without that floor).
  double v_rest = 0.0;
  int violated_at_rest = 0, at_rest = 0;
  for (const auto& r : reports.all) {
    if (static_cast<double>(r.utime) * 1e-6 >= t_payload) break;
    ++at_rest;
    v_rest = std::max(v_rest, r.v);
    if (r.status == lyapunov_report_t::CERT_VIOLATED) ++violated_at_rest;
  }
  std::printf("at rest: %d LYAPUNOV reports, max V %.3g J\n", at_rest, v_rest);
  EXPECT_GT(at_rest, 1000) << "one report per cycle for the first 2 s";
  EXPECT_EQ(violated_at_rest, 0) << "largest V at rest " << v_rest << " J";
  // And the arm is back at its set point (tracking, not only estimation; 2.3e-6 rad measured at 6
  // s).
  EXPECT_LT((run.plant().plant().truth().q - Eigen::Vector2d(0.3, 0.5)).norm(), 1e-4);
}

}  // namespace
}  // namespace arm::launch
