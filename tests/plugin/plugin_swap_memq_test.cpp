// A plugin's law hot-swapped in over the bus: the plant node (lockstep) and the controller node
// in one process over memq:// (as controller_node_memq_test), the controller's registry extended
// with examples/custom_law's plugin (or the library in ARM_TEST_PLUGIN, which the install test
// sets to the plugin it built out of tree against the installed package). pd_gravity runs from
// the start; while the arm moves a CONTROLLER_SELECT asks for bounded_spring_pd.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

#include "arm/controller/plugin_loader.hpp"
#include "memq_fixture.hpp"

namespace arm::controller {
namespace {

using namespace memq_testing;  // NOLINT(google-build-using-namespace): the fixture's vocabulary

const Eigen::Vector2d kGoal(1.0, -0.5);  // [rad]
constexpr std::int64_t kSwapAt = 400;    // state seq at which the swap is requested
constexpr double kDuration = 4.0;        // [s] sim time
const char* const kPluginLaw = "bounded_spring_pd";

std::string plugin_file() {
  const char* from_env = std::getenv("ARM_TEST_PLUGIN");
  return from_env != nullptr && *from_env != '\0' ? from_env : ARM_CUSTOM_LAW_PLUGIN;
}

double error_at(const arm_state_t& s) {
  return std::max(std::abs(s.q[0] - kGoal[0]), std::abs(s.q[1] - kGoal[1]));
}

TEST(PluginSwapMemq, PluginLawTakesOverAMovingArmAndReportsItsOwnCertificate) {
  std::cout << "plugin: " << plugin_file() << "\n";
  lcm::LCM lcm("memq://");
  const auto robot = two_link();
  plant::PlantNode plant(lcm, robot, rigid(), plant_opts(kDuration));
  ControllerNodeOptions options = controller_opts();  // pd_gravity from the first state
  options.registry = registry_with_plugins({plugin_file()});
  ControllerNode controller(lcm, robot, options);
  Observer obs(lcm);
  obs.set_point(kGoal);
  double speed_at_swap = 0.0;
  obs.script = [&](const arm_state_t& s) {
    if (s.seq == kSwapAt) {
      speed_at_swap = std::hypot(s.qd[0], s.qd[1]);
      // The same stiffness and damping as pd_gravity's at the set point; width 0.5 rad.
      obs.select(1, kPluginLaw, {{"kp", {20.0, 10.0}}, {"kd", {3.0, 0.5}}, {"width", {0.5}}});
    }
  };
  EXPECT_EQ(plant.run(), 0);
  obs.script = nullptr;
  while (lcm.handleTimeout(0) > 0) {
  }
  // The arm was moving when the selection arrived (pd_gravity's transient at 0.4 s: well above
  // the 1e-2 rad/s the conformance suite calls settled).
  EXPECT_GT(speed_at_swap, 0.1) << "the arm should be moving at the swap";

  // Every command after the swap's state is the plugin law's; before it, pd_gravity's.
  ASSERT_EQ(obs.commands.size(), obs.states.size());
  for (std::size_t k = 0; k < obs.commands.size(); ++k) {
    ASSERT_EQ(obs.commands[k].armed, 1) << "command " << k;
    ASSERT_EQ(obs.commands[k].law_name,
              static_cast<std::int64_t>(k) <= kSwapAt ? "pd_gravity" : kPluginLaw)
        << "command " << k;
  }
  EXPECT_EQ(controller.law_switch().num_swaps(), 2);  // the initial law and the plugin's
  EXPECT_EQ(controller.law_switch().num_refusals(), 0);

  // The certificate reports after the swap are the plugin law's own: its name, its V's
  // equation, certified (set point, exact gravity) and never violated.
  long from_plugin = 0;
  for (const auto& r : obs.reports) {
    ASSERT_NE(r.status, lyapunov_report_t::CERT_VIOLATED) << r.law_name << ": " << r.reason;
    if (r.state_seq <= kSwapAt) {
      EXPECT_EQ(r.law_name, "pd_gravity");
      continue;
    }
    ++from_plugin;
    ASSERT_EQ(r.law_name, kPluginLaw);
    ASSERT_NE(r.citation.find("log cosh"), std::string::npos) << r.citation;
    ASSERT_EQ(r.status, lyapunov_report_t::CERT_CERTIFIED) << r.reason;
    ASSERT_TRUE(std::isfinite(r.v) && r.v >= 0.0) << r.v;
  }
  EXPECT_GT(from_plugin, 3000);  // one per cycle from state 401 to 4000 (lyapunov_every = 1)

  // The status says the request was accepted and the plugin's law is active.
  ASSERT_FALSE(obs.statuses.empty());
  EXPECT_EQ(obs.statuses.back().active_law, kPluginLaw);
  EXPECT_EQ(obs.statuses.back().last_request_id, 1);
  EXPECT_EQ(obs.statuses.back().last_request_result, controller_status_t::RESULT_ACCEPTED);

  // And it brings the arm to the set point: 3.6 s at decay rates of ~4/s and ~14/s (the spring is
  // linear near the set point) leave far less than 1e-3 rad.
  std::cout << "error at the swap: " << error_at(obs.states[static_cast<std::size_t>(kSwapAt)])
            << " rad, at the end: " << error_at(obs.states.back()) << " rad\n";
  EXPECT_LT(error_at(obs.states.back()), 1e-3);
}

}  // namespace
}  // namespace arm::controller
