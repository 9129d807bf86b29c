// LyapunovReporter and plant_flags: arm_state_t's flags as the certificate reads them, and a
// report's segment rules (V' is not differenced across a restart; the envelope starts again).
#include "lyapunov_reporter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "arm/controller/registry.hpp"
#include "arm/model/loaders.hpp"
#include "arm_msgs/arm_state_t.hpp"

namespace arm::controller {
namespace {

using arm_msgs::arm_state_t;
using arm_msgs::lyapunov_report_t;

TEST(PlantFlags, EachJointFlagAndTheWatchdogAreRead) {
  const PlantFlags f = plant_flags(
      arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK,
      {arm_state_t::JOINT_FLAG_VOLTAGE_SATURATED, arm_state_t::JOINT_FLAG_CURRENT_SATURATED,
       arm_state_t::JOINT_FLAG_TORQUE_SATURATED, arm_state_t::JOINT_FLAG_AT_LOWER_LIMIT,
       arm_state_t::JOINT_FLAG_AT_UPPER_LIMIT, 0});
  ASSERT_EQ(f.joints.size(), 6u);
  EXPECT_TRUE(f.watchdog_fallback);
  EXPECT_TRUE(f.joints[0].voltage_saturated);
  EXPECT_TRUE(f.joints[1].current_saturated);
  EXPECT_TRUE(f.joints[2].torque_saturated);
  EXPECT_TRUE(f.joints[3].at_hard_stop);
  EXPECT_TRUE(f.joints[4].at_hard_stop);
  const PlantFlags::Joint& none = f.joints[5];
  EXPECT_FALSE(none.voltage_saturated || none.current_saturated || none.torque_saturated ||
               none.at_hard_stop);
  EXPECT_FALSE(plant_flags(arm_state_t::ARM_FLAG_LOCKSTEP, {0, 0}).watchdog_fallback);
}

// pd_gravity (Koditschek (1987), eq. 20, Theorem 3) on the 2-link arm moving toward its set
// point: the first report of a segment has no measured V' (NaN), the next has one; a restart
// makes the next report the first of a new segment again.
TEST(LyapunovReporter, VDotIsNotDifferencedAcrossARestart) {
  const auto robot =
      model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
  ControlContext context;
  context.model = robot.model;
  context.robot_model = robot.model;
  context.dt = 1e-3;
  auto law = default_registry().create("pd_gravity");
  ASSERT_TRUE(law->configure(context, {{"kp", {20.0, 10.0}}, {"kd", {3.0, 0.5}}}).ok);
  Reference ref;
  ref.q = Eigen::Vector2d(0.5, 0.25);
  ref.qd = Eigen::Vector2d::Zero();
  ref.qdd = Eigen::Vector2d::Zero();
  JointState s{0.0, Eigen::Vector2d::Zero(), Eigen::Vector2d(0.1, 0.05)};
  law->activate(s, ref);
  LyapunovReporter reporter({}, {}, 0.0, 1.0);
  LyapunovReportInputs sample;
  sample.plant = plant_flags(0, {0, 0});
  lyapunov_report_t m;
  auto report_at = [&](double t, bool restart) {
    s.time = t;
    s.q += 1e-3 * s.qd;
    sample.sim_time = t;
    sample.utime = std::llround(t * 1e6);
    sample.restart = restart;
    return reporter.report(*law, s, ref, sample, m);
  };
  EXPECT_EQ(report_at(0.0, true), CertificateStatus::kCertified) << m.reason;
  EXPECT_TRUE(std::isnan(m.vdot_measured));
  EXPECT_EQ(m.law_name, "pd_gravity");
  EXPECT_EQ(m.q_desired, (std::vector<double>{0.5, 0.25}));
  report_at(1e-3, false);
  EXPECT_TRUE(std::isfinite(m.vdot_measured));
  report_at(2e-3, true);
  EXPECT_TRUE(std::isnan(m.vdot_measured)) << "a restart begins a new segment";
}

}  // namespace
}  // namespace arm::controller
