// arm-planner: answers planning requests on the LCM bus. Parses the command line, loads the
// robot, opens LCM and runs PlannerNode until SIGINT/SIGTERM.
//   arm-planner --robot panda --gain kd=5
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <optional>
#include <variant>

#include "arm/launch/scenario.hpp"
#include "arm/messages/command_line.hpp"
#include "arm/messages/message_auth.hpp"
#include "arm/messages/node_support.hpp"
#include "arm/model/loaders.hpp"
#include "planner_node.hpp"
#include "scenario_nodes.hpp"

static int run_planner(int argc, char** argv) {
  CLI::App app{
      "The planner: answers <prefix>/PLANNER_REQUEST with <prefix>/PLAN_STATUS; an executed "
      "request publishes its task objective on <prefix>/ARM_OBJECTIVE (or an OMPL plan on "
      "<prefix>/ARM_REFERENCE) and selects the law that follows it on <prefix>/CONTROLLER_SELECT; "
      "with --supervise it plans around stalls (<prefix>/ARM_STALL) and reports each decision on "
      "<prefix>/SUPERVISOR."};
  std::string robot, robots_dir, lcm_url, scenario;
  std::vector<std::string> gains, tracking_gains, supervisor_params;
  arm::planner::PlannerNodeOptions opt;
  bool quiet = false;
  app.add_option("--robot", robot, "shipped robot name (launch/robots) or a robot .yaml file");
  app.add_option("--scenario", scenario,
                 "scenario file: robot, prefix and the planner: section (law, gains, re-send "
                 "period); options given here win");
  app.add_option("--robots-dir", robots_dir, "extra directory to search for robot files");
  app.add_option("--lcm-url", lcm_url, "LCM URL (default: LCM_DEFAULT_URL or LCM's default)");
  app.add_option("--prefix", opt.prefix, "channel prefix (default: the robot's name)");
  app.add_option("--gradient-law", opt.gradient_law, "law selected for an executed objective")
      ->capture_default_str();
  app.add_option("--gain", gains, "its gains, name=value, repeatable (kd=5, kd[6]=1)");
  app.add_option("--tracking-law", opt.tracking_law, "law selected for an executed OMPL plan")
      ->capture_default_str();
  app.add_option("--tracking-gain", tracking_gains, "its gains, name=value, repeatable");
  app.add_option("--acceleration-limit", opt.acceleration_limit,
                 "[rad/s^2] joint acceleration limit of OMPL trajectories (0 = 5, assumed)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--knot-interval", opt.knot_interval,
                 "[s] a knot every this long along an executed OMPL plan (0 = only at phase "
                 "boundaries); the same profile in a larger ARM_REFERENCE")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--trajectory-lead", opt.trajectory_lead,
                 "[s] a new plan is spliced into a running trajectory at its first rest knot at "
                 "least this far ahead (a fresh trajectory starts when the controller receives it)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--resend-period", opt.resend_period,
                 "[s] state time between re-sends of the objective in force (0 = never)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  auto& sv = opt.supervisor;
  app.add_flag("--supervise", sv.enabled,
               "supervise the objective in force: plan around its stalls (ARM_STALL) with OMPL, "
               "track the plan, hand back to the gradient law near the goal (SUPERVISOR)");
  app.add_option("--supervisor-planner", sv.planner, "OMPL planner for stalls")
      ->capture_default_str();
  app.add_option("--supervisor-param", supervisor_params,
                 "its parameters, name=value, repeatable (range=0.5)");
  app.add_option("--supervisor-time-limit", sv.time_limit, "[s] wall-time budget of each plan")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--handback-distance", sv.handback_distance,
                 "[m | rad] goal error below which tracking hands back to the gradient law")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--settle-time", sv.settle_time,
                 "[s] after the trajectory's end, hand back whatever the goal error")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-attempts", sv.max_attempts, "plans per objective version")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--tracking-hold", sv.tracking_hold,
                 "[s] a planned trajectory rests at its start this long after receipt")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--reselect-period", sv.reselect_period,
                 "[s] of state time before a hand-over not shown in the status is sent again")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--reselects", sv.reselects, "repetitions per hand-over")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--sender-id", opt.sender_id, "session id (> 0); default random")
      ->check(CLI::PositiveNumber);
  std::string auth_key_file;
  app.add_option("--auth-key", auth_key_file,
                 "key file (64 hex digits, mode 600): sign selections with it (HMAC-SHA256), for "
                 "a controller with authentication on. Default: off");
  app.add_flag("--quiet", quiet, "no request and refusal lines on stderr");
  if (const auto rc = arm::messages::parse_command_line(app, "arm-planner", argc, argv)) return *rc;
  if (robot.empty() && scenario.empty()) {
    fmt::print(stderr,
               "arm-planner: error: --robot is required (or a --scenario with a robot: key)\n");
    return 2;
  }
  std::optional<arm::launch::Scenario> loaded;
  if (!scenario.empty()) {
    try {
      loaded = arm::launch::load_scenario(scenario, robots_dir, robot);
    } catch (const std::exception& e) {
      fmt::print(stderr, "arm-planner: error: {}\n", e.what());
      return 2;
    }
    const auto given = [&](const char* name) { return app.count(name) > 0; };
    const arm::planner::PlannerNodeOptions from_file = arm::launch::planner_options(*loaded);
    if (!given("--prefix")) opt.prefix = from_file.prefix;
    if (!given("--gradient-law")) opt.gradient_law = from_file.gradient_law;
    if (!given("--gain")) opt.gradient_gains = from_file.gradient_gains;
    if (!given("--resend-period")) opt.resend_period = from_file.resend_period;
    if (!given("--tracking-law")) opt.tracking_law = from_file.tracking_law;
    if (!given("--tracking-gain")) opt.tracking_gains = from_file.tracking_gains;
    if (!given("--acceleration-limit")) opt.acceleration_limit = from_file.acceleration_limit;
    if (!given("--knot-interval")) opt.knot_interval = from_file.knot_interval;
    opt.tasks = from_file.tasks;
    if (from_file.supervisor.enabled) {
      // The file's supervisor section, with the options given here on top.
      const arm::planner::SupervisorOptions f = from_file.supervisor;
      sv.enabled = true;
      if (!given("--supervisor-planner")) sv.planner = f.planner;
      if (!given("--supervisor-param")) sv.params = f.params;
      if (!given("--supervisor-time-limit")) sv.time_limit = f.time_limit;
      if (!given("--handback-distance")) sv.handback_distance = f.handback_distance;
      if (!given("--settle-time")) sv.settle_time = f.settle_time;
      if (!given("--max-attempts")) sv.max_attempts = f.max_attempts;
      if (!given("--tracking-hold")) sv.tracking_hold = f.tracking_hold;
      if (!given("--reselect-period")) sv.reselect_period = f.reselect_period;
      if (!given("--reselects")) sv.reselects = f.reselects;
    }
  }
  if (!auth_key_file.empty()) {
    auto key = arm::messages::load_auth_key(auth_key_file);
    if (auto* error = std::get_if<std::string>(&key)) {
      fmt::print(stderr, "arm-planner: error: --auth-key: {}\n", *error);
      return 2;
    }
    opt.auth_key = std::get<arm::messages::AuthKey>(key);
  }
  for (const auto& p : supervisor_params) {
    arm::controller::ParameterValues parsed;
    if (const std::string bad = arm::launch::parse_gain(p, parsed); !bad.empty()) {
      fmt::print(stderr, "arm-planner: error: --supervisor-param: {}\n", bad);
      return 2;
    }
    for (const auto& [name, values] : parsed) sv.params.emplace_back(name, values.front());
  }
  for (const auto& g : gains) {
    if (const std::string bad = arm::launch::parse_gain(g, opt.gradient_gains); !bad.empty()) {
      fmt::print(stderr, "arm-planner: error: --{}\n", bad);
      return 2;
    }
  }
  for (const auto& g : tracking_gains) {
    if (const std::string bad = arm::launch::parse_gain(g, opt.tracking_gains); !bad.empty()) {
      fmt::print(stderr, "arm-planner: error: --tracking-{}\n", bad);
      return 2;
    }
  }
  opt.log = !quiet;
  arm::messages::install_stop_handler(nullptr, nullptr);
  arm::model::RobotDescription description;
  try {
    description = loaded && robot.empty()
                      ? loaded->robot_description
                      : arm::model::load_robot(robot, arm::model::robot_search_path(robots_dir));
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-planner: error: {}\n", e.what());
    return 2;
  }
  lcm::LCM lcm(lcm_url);
  if (!lcm.good()) {
    fmt::print(stderr, "arm-planner: error: cannot open LCM at '{}'; check --lcm-url\n",
               lcm_url.empty() ? "the default URL" : lcm_url);
    return 2;
  }
  std::unique_ptr<arm::planner::PlannerNode> node;
  try {
    node = std::make_unique<arm::planner::PlannerNode>(lcm, description, opt);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-planner: error: {}\n", e.what());
    return 2;
  }
  return arm::messages::run_until_signalled(*node);
}

int main(int argc, char** argv) {
  try {
    return run_planner(argc, argv);
  } catch (const std::exception& e) {
    std::fputs("arm-planner: error: ", stderr);
    std::fputs(e.what(), stderr);
    std::fputs("\n", stderr);
  } catch (...) {
    std::fputs("arm-planner: error: unknown exception\n", stderr);
  }
  return 3;
}
