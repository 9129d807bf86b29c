// arm-plant: the simulated arm on the bus. Parses the command line, loads the robot and the
// scenario (its robot, plant:, clock, duration, initial_q, prefix, payload events and the
// obstacles of its objective and task events; the controller's sections are validated but are
// not the plant's business), opens LCM and runs
// PlantNode until --duration or SIGINT/SIGTERM. Options given on the command line override the
// scenario.
//   arm-plant --robot planar_2link --clock lockstep --duration 5
//   arm-plant --robot panda --scenario launch/scenarios/x.yaml --lcm-url
//   udpm://239.255.76.67:7667?ttl=0
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <optional>
#include <variant>

#include "arm/config/scenario_file.hpp"
#include "arm/messages/command_line.hpp"
#include "arm/messages/message_auth.hpp"
#include "arm/messages/node_support.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/plant.hpp"
#include "arm/plant/plant_options.hpp"
#include "plant_node.hpp"
#include "plant_scenario.hpp"

static int run_plant(int argc, char** argv) {
  CLI::App app{
      "The simulated arm: a Bullet multibody with motors, transmissions, friction and saturation, "
      "on the LCM "
      "bus. Publishes <prefix>/ARM_STATE and <prefix>/REFUSAL, applies <prefix>/ARM_COMMAND, obeys "
      "<prefix>/SIM_CONTROL, takes its obstacles from <prefix>/ARM_OBJECTIVE (realtime; lockstep: "
      "the scenario's events)."};
  std::string robot, robots_dir, scenario, lcm_url, prefix, clock = "realtime";
  arm::plant::PlantNodeOptions opt;
  std::int64_t sender_id = 0;
  bool quiet = false;
  app.add_option("--robot", robot,
                 "shipped robot name (launch/robots) or path to a robot .yaml file (default: the "
                 "scenario's)");
  app.add_option("--robots-dir", robots_dir,
                 "extra directory to search for robot files (also ARM_ROBOTS_PATH)");
  app.add_option(
      "--scenario", scenario,
      "scenario YAML file: robot, clock, duration, initial_q, prefix and the plant: "
      "section (dt, actuator parts, sensors, fallback gains), payload events and the objective "
      "and task events' obstacles; options "
      "given here "
      "override it");
  app.add_option("--lcm-url", lcm_url,
                 "LCM URL, e.g. udpm://239.255.76.67:7667?ttl=0 or memq:// (default: "
                 "LCM_DEFAULT_URL or LCM's default)");
  app.add_option("--clock", clock,
                 "realtime: step on wall-clock time, hold the newest command; lockstep: publish "
                 "state k, wait for the command answering k, step")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  app.add_option("--rate", opt.publish_rate,
                 "[Hz] realtime state publish rate, at most 1/dt (default: every step)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--watchdog-timeout", opt.watchdog_timeout,
                 "[s] wall time without an accepted command before the fallback engages "
                 "(realtime), and the "
                 "silence after which another controller session may take over (both clocks)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-command-age", opt.max_command_age,
                 "[s] realtime: refuse a command answering a state published longer ago than "
                 "this (a late command; it does not feed the watchdog); 0 = no limit. Lockstep: "
                 "unused (default: the scenario's plant.max_command_age, else 0.02)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-command-jump", opt.max_command_jump,
                 "[commands] a command whose seq is more than this above the last one accepted "
                 "from a live controller session is refused until the next command follows it "
                 "(a forged seq far ahead cannot lock the controller out)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--duration", opt.duration,
                 "[s] sim time to run, then exit; 0 = until SIGINT/SIGTERM")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--queue-capacity", opt.command_queue_capacity,
                 "[messages] LCM's receive queue for ARM_COMMAND (LCM's own default is 30)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--resend-interval", opt.resend_interval,
                 "[s] lockstep: wall time after which an unanswered state is re-sent (same seq)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--prefix", prefix, "channel prefix (default: the robot's name)");
  app.add_option("--initial-q", opt.initial_q,
                 "[rad] initial joint positions, comma separated (default: 0 clamped into each "
                 "joint's range); "
                 "also the state ACTION_RESET returns to")
      ->delimiter(',');
  app.add_option(
         "--sender-id", sender_id,
         "session id of this plant (> 0); default random. Fix it for byte-identical lockstep runs; "
         "every start still draws a new session nonce that commands must echo, except in "
         "lockstep, where a fixed id keeps a fixed nonce (docs/safety.md)")
      ->check(CLI::PositiveNumber);
  app.add_option("--progress", opt.progress_interval,
                 "[s] print a progress line (sim time, steps/s, real-time factor) on stderr every "
                 "this much wall time; 0 = none")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  std::string auth_key_file;
  app.add_option("--auth-key", auth_key_file,
                 "key file (64 hex digits, mode 600): accept only commands signed with this key "
                 "(HMAC-SHA256); others are refused as REASON_UNAUTHENTICATED. Default: off");
  std::string integrator;
  app.add_option("--integrator", integrator,
                 "the links' rigid-body integrator: semi_implicit_euler or rk4 (default: the "
                 "scenario's plant.integrator, else semi_implicit_euler; plant/README.md)")
      ->check(CLI::IsMember({"semi_implicit_euler", "rk4"}));
  app.add_flag("--quiet", quiet,
               "do not print refusals on stderr (they are still published and counted)");
  if (const auto rc = arm::messages::parse_command_line(app, "arm-plant", argc, argv)) return *rc;

  if (robot.empty() && scenario.empty()) {
    fmt::print(stderr,
               "arm-plant: error: --robot is required (or a --scenario with a robot: key)\n");
    return 2;
  }
  arm::messages::install_stop_handler(nullptr, nullptr);  // remember an early signal
  if (app.count("--initial-q") > 0) opt.initial_q_origin = "--initial-q";
  arm::model::RobotDescription description;
  arm::plant::PlantOptions plant_options;
  try {
    // The plant's part of the scenario (plant_scenario.hpp), then each option given.
    std::optional<arm::config::ScenarioFile> s;
    if (!scenario.empty()) s = arm::config::open_scenario_file(scenario, robots_dir, robot);
    const auto given = [&](const char* name) { return app.count(name) > 0; };
    if (s) {
      plant_options = arm::plant::read_plant_section(*s);
      // The obstacles in force at t = 0; the later objective and task events' come in
      // plant_node_options_from's obstacle_events.
      plant_options.contact.obstacles = arm::plant::read_obstacle_schedule(*s).initial;
      const arm::plant::PlantNodeOptions f = arm::plant::plant_node_options_from(*s, plant_options);
      if (!given("--clock") && s->clock) {
        clock = *s->clock == arm::config::Clock::kLockstep ? "lockstep" : "realtime";
      }
      if (!given("--duration") && s->duration > 0.0) opt.duration = f.duration;
      if (!given("--max-command-age")) opt.max_command_age = f.max_command_age;
      if (!given("--initial-q")) {
        opt.initial_q = f.initial_q;
        opt.initial_q_origin = f.initial_q_origin;
      }
      if (!given("--prefix")) prefix = f.prefix;
      opt.payloads = f.payloads;                // the plant's own timed events: payload changes
      opt.obstacle_events = f.obstacle_events;  // and the objectives' obstacles
    }
    if (!integrator.empty()) plant_options.integrator = *arm::plant::parse_integrator(integrator);
    if (s) {
      description = s->robot_description;  // the file's robot, or --robot's
    } else {
      description = arm::model::load_robot(robot, arm::model::robot_search_path(robots_dir));
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-plant: error: {}\n", e.what());
    return 2;
  }
  if (!auth_key_file.empty()) {
    auto key = arm::messages::load_auth_key(auth_key_file);
    if (auto* error = std::get_if<std::string>(&key)) {
      fmt::print(stderr, "arm-plant: error: --auth-key: {}\n", *error);
      return 2;
    }
    opt.auth_key = std::get<arm::messages::AuthKey>(key);
  }
  opt.clock =
      clock == "lockstep" ? arm::plant::ClockMode::kLockstep : arm::plant::ClockMode::kRealtime;
  opt.prefix = prefix;
  opt.sender_id = sender_id;
  opt.log_refusals = !quiet;
  if (plant_options.fallback.kp <= 0.0 && plant_options.fallback.kd <= 0.0) {
    fmt::print(stderr,
               "arm-plant: warning: plant.fallback has kp = kd = 0, so the watchdog fallback only "
               "cancels gravity and "
               "will not stop a moving arm; set plant.fallback.kp [N m/rad] and kd [N m s/rad] in "
               "the scenario\n");
  }

  lcm::LCM lcm(lcm_url);
  if (!lcm.good()) {
    fmt::print(stderr,
               "arm-plant: error: cannot open LCM at '{}'; check --lcm-url (e.g. "
               "udpm://239.255.76.67:7667?ttl=0) "
               "and, for udpm, that a multicast route exists (ip route add 224.0.0.0/4 dev lo)\n",
               lcm_url.empty() ? "the default URL" : lcm_url);
    return 2;
  }

  std::unique_ptr<arm::plant::PlantNode> node;
  try {
    node = std::make_unique<arm::plant::PlantNode>(lcm, description, plant_options, opt);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-plant: error: {}\n", e.what());
    return 2;
  }
  return arm::messages::run_until_signalled(*node);
}

int main(int argc, char** argv) {
  try {
    return run_plant(argc, argv);
  } catch (const std::exception& e) {
    std::fputs("arm-plant: error: ", stderr);
    std::fputs(e.what(), stderr);
    std::fputs("\n", stderr);
  } catch (...) {
    std::fputs("arm-plant: error: unknown exception\n", stderr);
  }
  return 3;
}
