// arm-sim: a scenario's plant and controller nodes in one process over memq://, the bus written
// to an LCM log (lcm-logger's format) by this process. No network: the launcher's --memq.
//   arm-sim launch/scenarios/hotswap_panda.yaml --log /tmp/run.lcm
// One thread: PlantNode::run() dispatches every handler (the controller's and the logger's too),
// as in tests/controller_node/controller_node_memq_test.cpp.
// --arms N runs N copies of the scenario's nodes on the one bus (arm i on the channel prefix
// "<prefix>_<i>", launch/sim/fleet.hpp), in lockstep, each with its own --arm-set-point.
// --viewer PORT serves the browser viewer (tools/arm_viewer) from this process: memq:// has no
// other process to reach, so the bridge subscribes here; its threads push to the page and
// publish the page's controls, which this thread then dispatches.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <stdexcept>
#include <string>

#include "arm/launch/scenario.hpp"
#include "arm/messages/command_line.hpp"
#include "arm/messages/node_support.hpp"
#include "arm_geometry.hpp"
#include "bus_log.hpp"
#include "controller_node.hpp"
#include "fleet.hpp"
#include "live_bridge.hpp"
#include "page_files.hpp"
#include "plant_node.hpp"
#include "provenance.hpp"
#include "scenario_nodes.hpp"

namespace {

// The viewer's bridge on this process's bus for the arm on `prefix`, or null when `port` < 0
// (no --viewer). Throws what LiveBridge throws (a port in use, say).
std::unique_ptr<arm::viewer::LiveBridge> make_viewer(lcm::LCM& lcm, const arm::launch::Scenario& s,
                                                     const std::string& prefix, int port) {
  if (port < 0) return nullptr;
  arm::viewer::LiveBridgeOptions vopt;
  vopt.prefix = prefix;
  vopt.server = arm::viewer::page_server_options(port);
  vopt.laws = s.controller.registry;  // the built-in laws and controller.plugins'
  return std::make_unique<arm::viewer::LiveBridge>(
      lcm, std::make_unique<arm::viewer::ArmGeometry>(s.robot_description.model), vopt);
}

std::string log_line(const arm::logger::BusLog& log) { return "arm-sim: " + log.summary(); }

// --arms: the fleet in one thread; the viewer, if asked, shows arm 0.
int run_fleet(lcm::LCM& lcm, const arm::launch::Scenario& s, int arms,
              const std::vector<std::string>& set_points, bool quiet, double progress,
              int viewer_port, const arm::logger::BusLog* log) {
  std::vector<arm::launch::FleetArm> fleet_arms(static_cast<std::size_t>(arms));
  arm::launch::FleetOptions opt;
  opt.log = !quiet;
  opt.progress_interval = progress;
  std::unique_ptr<arm::launch::Fleet> fleet;
  try {
    for (const auto& text : set_points) {
      auto [i, q] = arm::launch::parse_arm_values(text, arms, s.robot_description.model.dof());
      fleet_arms[static_cast<std::size_t>(i)].set_point = std::move(q);
    }
    fleet = std::make_unique<arm::launch::Fleet>(lcm, s, fleet_arms, opt);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-sim: error: --arms {}: {}\n", arms, e.what());
    return 2;
  }
  std::unique_ptr<arm::viewer::LiveBridge> viewer;
  try {
    viewer = make_viewer(lcm, s, fleet->prefix(0), viewer_port);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-sim: error: viewer: {}\n", e.what());
    return 3;
  }
  if (viewer) fmt::print(stderr, "{} (arm 0 of {})\n", viewer->banner(), arms);
  fmt::print(stderr, "arm-sim: {} arms of {} on prefixes {} .. {}, lockstep, one thread\n", arms,
             s.name, fleet->prefix(0), fleet->prefix(arms - 1));
  std::fflush(stderr);
  arm::messages::install_stop_handler(
      [](void* p) { static_cast<arm::launch::Fleet*>(p)->request_stop(); }, fleet.get());
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = fleet->run();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  arm::messages::remove_stop_handler();
  if (viewer) {
    fmt::print(stderr, "{}\n", viewer->summary_line());
    viewer.reset();
  }
  const std::int64_t steps = fleet->total_steps();
  fmt::print(stderr,
             "arm-sim: {} arms: {} plant steps in {:.3f} s of wall time: {:.0f} control cycles/s "
             "in all, {:.0f} per arm{}\n",
             arms, steps, wall, wall > 0.0 ? static_cast<double>(steps) / wall : 0.0,
             wall > 0.0 ? static_cast<double>(steps) / wall / arms : 0.0,
             arm::messages::stop_signalled() ? " (stopped by signal)" : "");
  if (log) {
    fmt::print(stderr, "{}\n", log_line(*log));
    if (log->failures() > 0) return 3;
  }
  return rc;
}

}  // namespace

static int run_sim(int argc, char** argv) {
  CLI::App app{
      "A scenario's plant and controller in one process over memq://, logging the bus to an LCM "
      "log file (the launcher's --memq)."};
  std::string scenario_file, robots_dir, log_path, clock, run_mode;
  double duration = 0.0, progress = 0.0;
  std::int64_t plant_id = 0, controller_id = 0;
  bool quiet = false;
  int viewer_port = -1;
  int arms = 0;
  std::vector<std::string> arm_set_points;
  app.add_option("scenario", scenario_file, "scenario YAML file")->required();
  app.add_option("--robots-dir", robots_dir, "extra directory to search for robot files");
  app.add_option("--log", log_path,
                 "LCM log file to write (default: none); its first event is the run's "
                 "provenance (<prefix>/PROVENANCE: scenario, robot, build)");
  app.add_option("--run-mode", run_mode,
                 "how the run was started, for the log's provenance (default: 'arm-sim, CLOCK "
                 "clock')");
  app.add_option("--duration", duration, "[s] sim time (default: the scenario's)")
      ->check(CLI::PositiveNumber);
  app.add_option("--clock", clock, "lockstep or realtime (default: the scenario's, else lockstep)")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  app.add_option("--progress", progress, "[s] wall time between progress lines on stderr; 0 = none")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--plant-sender-id", plant_id, "fix the plant's session id (> 0)")
      ->check(CLI::PositiveNumber);
  app.add_option("--controller-sender-id", controller_id, "fix the controller's session id (> 0)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--quiet", quiet, "no refusal lines on stderr");
  app.add_option("--viewer", viewer_port,
                 "serve the browser viewer on http://127.0.0.1:PORT/ (0: any free port)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--arms", arms,
                 "run N arms of the scenario on the one bus, arm i on prefix <prefix>_<i> "
                 "(lockstep)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--arm-set-point", arm_set_points,
                 "with --arms: arm I's set point, I:q1,q2,... [rad] (repeatable)");
  if (const auto rc = arm::messages::parse_command_line(app, "arm-sim", argc, argv)) return *rc;
  arm::launch::Scenario s;
  try {
    s = arm::launch::load_scenario(scenario_file, robots_dir);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-sim: error: {}\n", e.what());
    return 2;
  }
  if (!clock.empty()) {
    s.clock = clock == "lockstep" ? arm::launch::Clock::kLockstep : arm::launch::Clock::kRealtime;
  }
  if (!s.clock) s.clock = arm::launch::Clock::kLockstep;
  if (duration > 0.0) s.duration = duration;
  if (!(s.duration > 0.0)) {
    fmt::print(stderr,
               "arm-sim: error: {}: no duration (give duration: in the file or --duration)\n",
               s.file);
    return 2;
  }

  arm::messages::install_stop_handler(nullptr, nullptr);
  lcm::LCM lcm("memq://");
  if (!lcm.good()) {
    fmt::print(stderr, "arm-sim: error: cannot open LCM at memq://\n");
    return 3;
  }
  std::unique_ptr<arm::logger::BusLog> log;
  if (!log_path.empty()) {
    arm::logger::BusLogOptions log_options;
    log_options.overwrite = true;  // --log names the file to write, as it always has
    try {
      log = std::make_unique<arm::logger::BusLog>(lcm, log_path, log_options);
    } catch (const std::runtime_error& e) {
      fmt::print(stderr, "arm-sim: error: --log: {}\n", e.what());
      return 2;
    }
    // Before the bus is first dispatched: the log's first event says what ran.
    if (run_mode.empty()) {
      run_mode = fmt::format("arm-sim, {} clock{}",
                             *s.clock == arm::launch::Clock::kLockstep ? "lockstep" : "realtime",
                             arms > 0 ? fmt::format(", {} arms", arms) : "");
    }
    try {
      arm::launch::write_provenance(*log, s, "arm-sim", run_mode);
    } catch (const std::runtime_error& e) {
      fmt::print(stderr, "arm-sim: error: --log: {}\n", e.what());
      return 3;
    }
  }
  if (!arm_set_points.empty() && arms == 0) {
    fmt::print(stderr, "arm-sim: error: --arm-set-point needs --arms N\n");
    return 2;
  }
  if (arms > 0) {
    if (clock == "realtime") {
      fmt::print(stderr,
                 "arm-sim: error: --arms runs the fleet in lockstep (one thread steps "
                 "every plant); drop --clock realtime\n");
      return 2;
    }
    if (plant_id > 0 || controller_id > 0) {
      fmt::print(stderr,
                 "arm-sim: error: --arms picks each arm's session ids itself; drop "
                 "--plant-sender-id and --controller-sender-id\n");
      return 2;
    }
    return run_fleet(lcm, s, arms, arm_set_points, quiet, progress, viewer_port, log.get());
  }
  arm::controller::ControllerNodeOptions copt;
  copt.sender_id = controller_id;
  copt.log = !quiet;
  copt = arm::launch::controller_options(s, copt);
  arm::plant::PlantNodeOptions popt;
  popt.sender_id = plant_id;
  popt.log_refusals = !quiet;
  popt.progress_interval = progress;
  popt.resend_interval = 1.0;  // memq loses nothing
  popt = arm::launch::plant_node_options(s, popt);
  arm::planner::PlannerNodeOptions nopt;
  nopt.sender_id = controller_id > 0 ? controller_id + 1 : 0;
  nopt.log = !quiet;
  nopt = arm::launch::planner_options(s, nopt);
  std::unique_ptr<arm::controller::ControllerNode> controller;
  std::unique_ptr<arm::planner::PlannerNode> planner;
  std::unique_ptr<arm::plant::PlantNode> plant;
  try {
    controller = std::make_unique<arm::controller::ControllerNode>(lcm, s.robot_description, copt);
    planner = std::make_unique<arm::planner::PlannerNode>(lcm, s.robot_description, nopt);
    plant = std::make_unique<arm::plant::PlantNode>(lcm, s.robot_description, s.plant, popt);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-sim: error: {}\n", e.what());
    return 2;
  }
  std::unique_ptr<arm::viewer::LiveBridge> viewer;
  try {
    viewer = make_viewer(lcm, s, s.channel_prefix(), viewer_port);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-sim: error: viewer: {}\n", e.what());
    return 3;
  }
  fmt::print(stderr, "{}\n{}\n{}\n", controller->banner(), planner->banner(), plant->banner());
  if (viewer) fmt::print(stderr, "{}\n", viewer->banner());
  std::fflush(stderr);
  arm::messages::install_stop_handler(
      [](void* p) { static_cast<arm::plant::PlantNode*>(p)->request_stop(); }, plant.get());
  const int rc = plant->run();
  arm::messages::remove_stop_handler();
  // The plant's last state (and what answers it) is still queued on memq://: deliver it, so the
  // log ends with the state at the scenario's duration.
  for (int k = 0; k < 1000 && lcm.handleTimeout(0) > 0; ++k) {
  }
  const char* signalled = arm::messages::stop_signalled() ? " (stopped by signal)" : "";
  if (viewer) {
    fmt::print(stderr, "{}\n", viewer->summary_line());
    viewer.reset();
  }
  fmt::print(stderr, "{}{}\n{}{}\n{}{}\n", plant->summary_line(), signalled,
             controller->summary_line(), signalled, planner->summary_line(), signalled);
  if (log) {
    fmt::print(stderr, "{}\n", log_line(*log));
    if (log->failures() > 0) return 3;
  }
  return rc;
}

int main(int argc, char** argv) {
  try {
    return run_sim(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arm-sim: error: %s\n", e.what());
  } catch (...) {
    std::fputs("arm-sim: error: unknown exception\n", stderr);
  }
  return 3;
}
