// arm-planner: answers planning requests on the LCM bus. Parses the command line, loads the
// robot, opens LCM and runs PlannerNode until SIGINT/SIGTERM.
//   arm-planner --robot panda --gain kd=5
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "arm/config/scenario_file.hpp"
#include "arm/controller/gains_reading.hpp"
#include "arm/controller/registry.hpp"
#include "arm/messages/command_line.hpp"
#include "arm/messages/message_auth.hpp"
#include "arm/messages/node_support.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/plant_options.hpp"
#include "planner_node.hpp"
#include "planner_scenario.hpp"

namespace {

using arm::planner::PlannerNodeOptions;

// The flag of a configuration key (planner_config.hpp).
std::string flag_of(const std::string& key) {
  static const std::map<std::string, std::string> flags = {
      {"law", "--gradient-law"},
      {"gains", "--gain"},
      {"tracking_law", "--tracking-law"},
      {"tracking_gains", "--tracking-gain"},
      {"acceleration_limit", "--acceleration-limit"},
      {"knot_interval", "--knot-interval"},
      {"resend_period", "--resend-period"},
      {"trajectory_lead", "--trajectory-lead"},
      {"supervisor.planner", "--supervisor-planner"},
      {"supervisor.params", "--supervisor-param"},
      {"supervisor.time_limit", "--supervisor-time-limit"},
      {"supervisor.handback_distance", "--handback-distance"},
      {"supervisor.settle_time", "--settle-time"},
      {"supervisor.max_attempts", "--max-attempts"},
      {"supervisor.tracking_hold", "--tracking-hold"},
      {"supervisor.reselect_period", "--reselect-period"},
      {"supervisor.reselects", "--reselects"}};
  const auto it = flags.find(key);
  return it == flags.end() ? key : it->second;
}

}  // namespace

static int run_planner(int argc, char** argv) {
  CLI::App app{
      "The planner: answers <prefix>/PLANNER_REQUEST with <prefix>/PLAN_STATUS; an executed "
      "request publishes its task objective on <prefix>/ARM_OBJECTIVE (or an OMPL plan on "
      "<prefix>/ARM_REFERENCE) and selects the law that follows it on <prefix>/CONTROLLER_SELECT; "
      "with --supervise it plans around stalls (<prefix>/ARM_STALL) and reports each decision on "
      "<prefix>/SUPERVISOR."};
  std::string robot, robots_dir, lcm_url, scenario;
  std::vector<std::string> gains, tracking_gains, supervisor_params;
  bool quiet = false;
  // What the flags say: each flag that sets one field of the options is bound to `cli` (so the
  // help shows the defaults) and, when given, copied onto the options after the scenario's
  // values (a flag given wins over its key).
  PlannerNodeOptions cli;
  std::vector<std::pair<CLI::Option*, std::function<void(PlannerNodeOptions&)>>> fields;
  const auto field = [&](const std::string& flag, auto access, const std::string& help) {
    CLI::Option* o = app.add_option(flag, access(cli), help);
    fields.emplace_back(o, [access, &cli](PlannerNodeOptions& to) { access(to) = access(cli); });
    return o;
  };
  app.add_option("--robot", robot, "shipped robot name (launch/robots) or a robot .yaml file");
  app.add_option("--scenario", scenario,
                 "scenario file: robot, prefix and the planner: section (law, gains, re-send "
                 "period); options given here win");
  app.add_option("--robots-dir", robots_dir, "extra directory to search for robot files");
  app.add_option("--lcm-url", lcm_url, "LCM URL (default: LCM_DEFAULT_URL or LCM's default)");
  field(
      "--prefix", [](auto& o) -> auto& { return o.prefix; },
      "channel prefix (default: the robot's name)");
  field(
      "--gradient-law", [](auto& o) -> auto& { return o.gradient_law; },
      "law selected for an executed objective")
      ->capture_default_str();
  app.add_option("--gain", gains, "its gains, name=value, repeatable (kd=5, kd[6]=1)");
  field(
      "--tracking-law", [](auto& o) -> auto& { return o.tracking_law; },
      "law selected for an executed OMPL plan")
      ->capture_default_str();
  app.add_option("--tracking-gain", tracking_gains, "its gains, name=value, repeatable");
  field(
      "--acceleration-limit", [](auto& o) -> auto& { return o.acceleration_limit; },
      "[rad/s^2] joint acceleration limit of OMPL trajectories (0 = 5, assumed)")
      ->check(CLI::NonNegativeNumber);
  field(
      "--knot-interval", [](auto& o) -> auto& { return o.knot_interval; },
      "[s] a knot every this long along an executed OMPL plan (0 = only at phase "
      "boundaries); the same profile in a larger ARM_REFERENCE")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  field(
      "--trajectory-lead", [](auto& o) -> auto& { return o.trajectory_lead; },
      "[s] a new plan is spliced into a running trajectory at its first rest knot at "
      "least this far ahead (a fresh trajectory starts when the controller receives it)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  field(
      "--resend-period", [](auto& o) -> auto& { return o.resend_period; },
      "[s] state time between re-sends of the objective in force (0 = never)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  bool supervise = false;
  app.add_flag("--supervise", supervise,
               "supervise the objective in force: plan around its stalls (ARM_STALL) with OMPL, "
               "track the plan, hand back to the gradient law near the goal (SUPERVISOR)");
  field(
      "--supervisor-planner", [](auto& o) -> auto& { return o.supervisor.planner; },
      "OMPL planner for stalls")
      ->capture_default_str();
  app.add_option("--supervisor-param", supervisor_params,
                 "its parameters, name=value, repeatable (range=0.5)");
  field(
      "--supervisor-time-limit", [](auto& o) -> auto& { return o.supervisor.time_limit; },
      "[s] wall-time budget of each plan")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      "--handback-distance", [](auto& o) -> auto& { return o.supervisor.handback_distance; },
      "[m | rad] goal error below which tracking hands back to the gradient law")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      "--settle-time", [](auto& o) -> auto& { return o.supervisor.settle_time; },
      "[s] after the trajectory's end, hand back whatever the goal error")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  field(
      "--max-attempts", [](auto& o) -> auto& { return o.supervisor.max_attempts; },
      "plans per objective version")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  field(
      "--tracking-hold", [](auto& o) -> auto& { return o.supervisor.tracking_hold; },
      "[s] a planned trajectory rests at its start this long after receipt")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  field(
      "--reselect-period", [](auto& o) -> auto& { return o.supervisor.reselect_period; },
      "[s] of state time before a hand-over not shown in the status is sent again")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      "--reselects", [](auto& o) -> auto& { return o.supervisor.reselects; },
      "repetitions per hand-over")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  field(
      "--sender-id", [](auto& o) -> auto& { return o.sender_id; },
      "session id (> 0); default random")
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
  // The options: the scenario's (its common part, the planner: section and the task events) or
  // the defaults; then each flag given.
  const auto given = [&](const char* name) { return app.count(name) > 0; };
  PlannerNodeOptions opt;
  std::optional<arm::config::ScenarioFile> loaded;
  if (!scenario.empty()) {
    try {
      loaded = arm::config::open_scenario_file(scenario, robots_dir, robot);
      const double dt = loaded->has("plant") ? arm::plant::load_plant_options(scenario, "plant").dt
                                             : arm::plant::PlantOptions{}.dt;
      const auto laws = arm::planner::scenario_laws(*loaded);
      opt = arm::planner::planner_options_from(
          *loaded, laws ? *laws : arm::controller::default_registry(), dt);
    } catch (const std::exception& e) {
      fmt::print(stderr, "arm-planner: error: {}\n", e.what());
      return 2;
    }
  }
  for (const auto& [option, copy] : fields) {
    if (option->count() > 0) copy(opt);
  }
  if (supervise) opt.supervisor.enabled = true;
  if (given("--gain")) opt.gradient_gains.clear();
  if (given("--tracking-gain")) opt.tracking_gains.clear();
  if (given("--supervisor-param")) opt.supervisor.params.clear();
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
    if (const std::string bad = arm::controller::parse_gain(p, parsed); !bad.empty()) {
      fmt::print(stderr, "arm-planner: error: --supervisor-param: {}\n", bad);
      return 2;
    }
    for (const auto& [name, values] : parsed)
      opt.supervisor.params.emplace_back(name, values.front());
  }
  for (const auto& g : gains) {
    if (const std::string bad = arm::controller::parse_gain(g, opt.gradient_gains); !bad.empty()) {
      fmt::print(stderr, "arm-planner: error: --{}\n", bad);
      return 2;
    }
  }
  for (const auto& g : tracking_gains) {
    if (const std::string bad = arm::controller::parse_gain(g, opt.tracking_gains); !bad.empty()) {
      fmt::print(stderr, "arm-planner: error: --tracking-{}\n", bad);
      return 2;
    }
  }
  // Each value is named where it came from: the flag given, else the scenario's key.
  try {
    opt.validate([&](const std::string& key) {
      std::string flag = flag_of(key);
      const CLI::Option* o = app.get_option_no_throw(flag);
      if ((o != nullptr && o->count() > 0) || !loaded) return flag;
      return fmt::format("{}: key 'planner.{}'", scenario, key);
    });
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-planner: error: {}\n", e.what());
    return 2;
  }
  opt.log = !quiet;
  arm::messages::install_stop_handler(nullptr, nullptr);
  arm::model::RobotDescription description;
  try {
    description = loaded ? loaded->robot_description  // the file's robot, or --robot's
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
