// arm-controller: the control laws on the bus. Parses the command line, loads the robot, opens
// LCM and runs ControllerNode until SIGINT/SIGTERM.
//   arm-controller --robot planar_2link --clock lockstep --law pd_gravity --gain kp=20 --gain kd=4
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <lcm/lcm-cpp.hpp>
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
#include "controller_node.hpp"
#include "controller_scenario.hpp"
#include "plugin_option.hpp"

namespace {

using arm::controller::ControllerNodeOptions;
using arm::controller::parse_gain;

// The flag of a configuration key: "rest.speed" is --rest-speed (controller_config.hpp).
std::string flag_of(const std::string& key) {
  std::string flag = "--" + key;
  std::replace(flag.begin(), flag.end(), '.', '-');
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

}  // namespace

static int run_controller(int argc, char** argv) {
  CLI::App app{
      "The controller: runs a control law of Koditschek (1987) on the LCM bus, answers every "
      "<prefix>/ARM_STATE with one <prefix>/ARM_COMMAND, hot-swaps laws on "
      "<prefix>/CONTROLLER_SELECT, follows <prefix>/ARM_REFERENCE, publishes "
      "<prefix>/CONTROLLER_STATUS, <prefix>/LYAPUNOV and <prefix>/REFUSAL."};
  std::string robot, robots_dir, lcm_url, scenario, clock = "realtime";
  std::vector<std::string> gains;
  bool list = false, quiet = false;
  // What the flags say: each flag that sets one field of the options is bound to `cli` (so the
  // help shows the defaults) and, when given, copied onto the options after the scenario's
  // values (a flag given wins over its key).
  ControllerNodeOptions cli;
  std::vector<std::pair<CLI::Option*, std::function<void(ControllerNodeOptions&)>>> fields;
  const auto field = [&](CLI::App* where, const std::string& flag, auto access,
                         const std::string& help) {
    CLI::Option* o = where->add_option(flag, access(cli), help);
    fields.emplace_back(o, [access, &cli](ControllerNodeOptions& to) { access(to) = access(cli); });
    return o;
  };
  app.add_option("--robot", robot, "shipped robot name (launch/robots) or a robot .yaml file");
  app.add_option("--robots-dir", robots_dir, "extra directory to search for robot files");
  app.add_option("--scenario", scenario,
                 "scenario YAML file: robot, clock, prefix, the controller: section (plugins, law, "
                 "gains, ...), the plant's dt and the timed events; options given here override "
                 "it");
  app.add_option("--lcm-url", lcm_url, "LCM URL (default: LCM_DEFAULT_URL or LCM's default)");
  field(
      &app, "--prefix", [](auto& o) -> auto& { return o.prefix; },
      "channel prefix (default: the robot's name)");
  app.add_option("--law", cli.law, "initial law (registry name); default: none, answer unarmed");
  std::vector<std::string> plugins;
  arm::controller::add_plugin_option(
      app, plugins,
      "Its laws are selectable by --law and over CONTROLLER_SELECT like the built-in ones");
  app.add_option("--gain", gains,
                 "parameter of the initial law, name=value; repeat it (kp=20, kd[1]=0.5; a "
                 "repeated name appends, e.g. a full matrix row by row)");
  app.add_option("--clock", clock, "lockstep or realtime (default realtime)")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  field(
      &app, "--state-timeout", [](auto& o) -> auto& { return o.state_timeout; },
      "[s] realtime: wall time without a state after which the controller stops "
      "commanding and says so in its status")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      &app, "--queue-capacity", [](auto& o) -> auto& { return o.state_queue_capacity; },
      "[messages] LCM's receive queue for ARM_STATE (LCM's own default is 30)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  field(
      &app, "--async-reference-bytes", [](auto& o) -> auto& { return o.async_reference_bytes; },
      "[bytes] realtime: an ARM_REFERENCE larger than this is decoded on a thread of "
      "its own and takes effect at the first state after it is ready, so that commands "
      "do not pause for it; 0 = decode every one in the control loop")
      ->capture_default_str();
  field(
      &app, "--max-state-jump", [](auto& o) -> auto& { return o.max_state_jump; },
      "[states] a state whose seq is more than this above the newest of a live plant "
      "session is refused until the next state follows it (a forged seq far ahead "
      "cannot lock the controller out)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      &app, "--max-torque-jump", [](auto& o) -> auto& { return o.max_torque_jump; },
      "[N m] largest per-joint change of command a swap may cause; larger swaps are "
      "refused")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      &app, "--lyapunov-every", [](auto& o) -> auto& { return o.lyapunov_every; },
      "[cycles] publish <prefix>/LYAPUNOV on every N-th cycle only (V' is then "
      "differenced over N cycles); fewer datagrams per cycle on a loaded bus")
      ->check(CLI::PositiveNumber);
  field(
      &app, "--lyapunov-floor", [](auto& o) -> auto& { return o.lyapunov_monitor.absolute_floor; },
      "[V's unit: J, or rad^2/s^2 for laws normalised by M] V below this is not "
      "checked for CERT_VIOLATED (rounding noise of an arm at rest at its set point)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  field(
      &app, "--rest-speed", [](auto& o) -> auto& { return o.rest.speed; },
      "[rad/s] a set-point law's arm is at rest while every |q'_j| is below this "
      "(with --rest-dwell and --rest-tolerance: a rest away from the set point is "
      "CERT_VIOLATED)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      &app, "--rest-dwell", [](auto& o) -> auto& { return o.rest.dwell; },
      "[s] how long |q'| must stay below --rest-speed before it is a rest")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      &app, "--rest-tolerance", [](auto& o) -> auto& { return o.rest.tolerance; },
      "[rad] |q - q_d| beyond which a rest contradicts a set-point certificate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      &app, "--envelope-domain", [](auto& o) -> auto& { return o.envelope_domain; },
      "[rad, rad/s stacked] radius of the domain the laws' error envelopes are proven "
      "on (Theorem 4's eq. 26)")
      ->check(CLI::PositiveNumber);
  field(
      &app, "--disturbance-bound", [](auto& o) -> auto& { return o.disturbance_bound; },
      "[rad/s^2] bound on the disturbance |d| that sec. 2.2.2's envelope assumes")
      ->check(CLI::NonNegativeNumber);
  field(
      &app, "--status-period", [](auto& o) -> auto& { return o.status_period; },
      "[s] status period (lockstep: sim time, realtime: wall time)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      &app, "--dt", [](auto& o) -> auto& { return o.dt; },
      "[s] control period the laws are told (the plant's dt)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      &app, "--set-point", [](auto& o) -> auto& { return o.set_point; },
      "[rad] reference while no ARM_REFERENCE was received (default: the first "
      "state's q)")
      ->delimiter(',');
  auto* stall = app.add_option_group("stall detection (sec. 4.2.2, task-encoding laws)");
  field(
      stall, "--stall-velocity", [](auto& o) -> auto& { return o.stall.velocity_threshold; },
      "[rad/s] |q'| below this counts as at rest")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      stall, "--stall-gradient", [](auto& o) -> auto& { return o.stall.gradient_threshold; },
      "[N m] |D_q eps~| below this is a critical point of the objective")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      stall, "--stall-sigma", [](auto& o) -> auto& { return o.stall.sigma_threshold; },
      "[m/rad] sigma_min(Dg) below this is a kinematic singularity")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      stall, "--stall-goal-tolerance", [](auto& o) -> auto& { return o.stall.goal_tolerance; },
      "[m or rad] goal error below this is at the goal (no stall)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      stall, "--stall-dwell", [](auto& o) -> auto& { return o.stall.dwell_time; },
      "[s] how long the conditions must hold before a stall event")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  field(
      stall, "--stall-resend-period", [](auto& o) -> auto& { return o.stall_resend_period; },
      "[s] re-send the stall event (same seq) this often while the arm stays at "
      "the stall (0 = once)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  auto* guard = app.add_option_group("certificate guard (off unless --guard is given)");
  std::string guard_spec;
  arm::controller::CertificateGuardOptions guard_options;
  guard
      ->add_option("--guard", guard_spec,
                   "LAW[:name=value,...]: when the active law's certificate is CERT_VIOLATED in "
                   "--guard-violations consecutive LYAPUNOV reports, or its error leaves the "
                   "law's envelope, swap to LAW (e.g. pd_gravity:kp=30,kd=6) holding the "
                   "position of that state, and say why in CONTROLLER_STATUS; it never swaps "
                   "back by itself. Gains not given take the law's defaults")
      ->type_name("LAW[:GAINS]");
  guard
      ->add_option("--guard-violations", guard_options.violations,
                   "[reports] consecutive CERT_VIOLATED reports that trip the guard")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  bool guard_no_envelope = false;
  guard->add_flag("--guard-no-envelope", guard_no_envelope,
                  "do not trip when the error leaves the law's envelope (error_bound)");
  guard
      ->add_option("--guard-max-torque-jump", guard_options.max_torque_jump,
                   "[N m] largest per-joint change of command the guard's swap may cause "
                   "(default: unbounded; a refused swap is asked again at every report)")
      ->check(CLI::PositiveNumber);
  field(
      &app, "--sender-id", [](auto& o) -> auto& { return o.sender_id; },
      "session id (> 0); default random")
      ->check(CLI::PositiveNumber);
  app.add_flag("--list-laws", list, "print the registered laws and exit");
  std::string auth_key_file;
  app.add_option("--auth-key", auth_key_file,
                 "key file (64 hex digits, mode 600): sign commands with it and accept only "
                 "selections signed with it (HMAC-SHA256). Default: off");
  app.add_flag("--quiet", quiet, "no refusal lines on stderr (still published and counted)");
  if (const auto rc = arm::messages::parse_command_line(app, "arm-controller", argc, argv))
    return *rc;
  const auto given = [&](const char* name) { return app.count(name) > 0; };
  std::shared_ptr<const arm::controller::Registry> plugin_registry;
  if (!plugins.empty()) {
    plugin_registry = arm::controller::load_plugin_option(plugins, "arm-controller");
    if (!plugin_registry) return 2;
  }
  if (list) {
    const arm::controller::Registry& laws =
        plugin_registry ? *plugin_registry : arm::controller::default_registry();
    for (const auto& name : laws.names()) fmt::print("{}\n", name);
    return 0;
  }
  if (robot.empty() && scenario.empty()) {
    fmt::print(stderr,
               "arm-controller: error: --robot is required (or a --scenario with a robot: key)\n");
    return 2;
  }
  // The options: the scenario's (its common part, the plant's dt, the controller: section and
  // the controller's events) or the defaults; then each flag given.
  ControllerNodeOptions opt;
  std::optional<arm::config::ScenarioFile> loaded;
  if (!scenario.empty()) {
    try {
      loaded = arm::config::open_scenario_file(scenario, robots_dir, robot);
      const double dt = loaded->has("plant") ? arm::plant::load_plant_options(scenario, "plant").dt
                                             : arm::plant::PlantOptions{}.dt;
      opt = arm::controller::controller_options_from(*loaded, dt);
    } catch (const std::exception& e) {
      fmt::print(stderr, "arm-controller: error: {}\n", e.what());
      return 2;
    }
    if (!given("--clock") && loaded->clock) {
      clock = *loaded->clock == arm::config::Clock::kLockstep ? "lockstep" : "realtime";
    }
  }
  for (const auto& [option, copy] : fields) {
    if (option->count() > 0) copy(opt);
  }
  if (given("--law")) opt.law = cli.law;
  // --law or --gain: the command line's gains (--gain alone: new gains for the scenario's law)
  if (given("--law") || given("--gain")) opt.parameters.clear();
  if (opt.registry && !plugins.empty()) {
    // The scenario's controller.plugins, then each --plugin it does not load already.
    std::vector<std::string> all = opt.plugins;
    for (const auto& p : plugins) {
      std::error_code ec;
      const bool loaded_already = std::any_of(all.begin(), all.end(), [&](const std::string& q) {
        return std::filesystem::equivalent(p, q, ec);
      });
      if (!loaded_already) all.push_back(p);
    }
    opt.registry = arm::controller::load_plugin_option(all, "arm-controller");
    if (!opt.registry) return 2;
    opt.plugins = all;
  } else if (!opt.registry) {
    opt.registry = plugin_registry;
    opt.plugins = plugins;
  }
  if (!guard_spec.empty()) {
    // LAW[:name=value,name=value,...]
    const auto colon = guard_spec.find(':');
    guard_options.law = guard_spec.substr(0, colon);
    guard_options.gains.clear();
    if (guard_options.law.empty()) {
      fmt::print(stderr,
                 "arm-controller: error: --guard '{}': no law before ':' (e.g. "
                 "--guard pd_gravity:kp=30,kd=6)\n",
                 guard_spec);
      return 2;
    }
    std::string rest = colon == std::string::npos ? "" : guard_spec.substr(colon + 1);
    if (colon != std::string::npos && rest.empty()) {
      fmt::print(stderr, "arm-controller: error: --guard '{}': no gains after ':'\n", guard_spec);
      return 2;
    }
    while (!rest.empty()) {
      const auto comma = rest.find(',');
      const std::string one = rest.substr(0, comma);
      if (const std::string bad = parse_gain(one, guard_options.gains); !bad.empty()) {
        fmt::print(stderr, "arm-controller: error: --guard: {}\n", bad);
        return 2;
      }
      rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    }
    opt.guard = guard_options;
  }
  const bool guard_tuned = given("--guard-violations") || given("--guard-no-envelope") ||
                           given("--guard-max-torque-jump");
  if (guard_tuned && !opt.guard) {
    fmt::print(stderr,
               "arm-controller: error: --guard-violations, --guard-no-envelope and "
               "--guard-max-torque-jump need --guard (or controller.guard in the "
               "--scenario)\n");
    return 2;
  }
  if (opt.guard) {
    if (given("--guard-violations")) opt.guard->violations = guard_options.violations;
    if (guard_no_envelope) opt.guard->envelope = false;
    if (given("--guard-max-torque-jump"))
      opt.guard->max_torque_jump = guard_options.max_torque_jump;
  }
  for (const auto& g : gains) {
    if (const std::string bad = parse_gain(g, opt.parameters); !bad.empty()) {
      fmt::print(stderr, "arm-controller: error: --{}\n", bad);
      return 2;
    }
  }
  if (!gains.empty() && opt.law.empty()) {
    fmt::print(stderr, "arm-controller: error: --gain needs --law\n");
    return 2;
  }
  if (!auth_key_file.empty()) {
    auto key = arm::messages::load_auth_key(auth_key_file);
    if (auto* error = std::get_if<std::string>(&key)) {
      fmt::print(stderr, "arm-controller: error: --auth-key: {}\n", *error);
      return 2;
    }
    opt.auth_key = std::get<arm::messages::AuthKey>(key);
  }
  opt.clock = clock == "lockstep" ? arm::controller::ControllerClock::kLockstep
                                  : arm::controller::ControllerClock::kRealtime;
  opt.log = !quiet;

  arm::messages::install_stop_handler(nullptr, nullptr);  // remember an early signal
  arm::model::RobotDescription description;
  try {
    if (loaded) {
      description = loaded->robot_description;  // the file's robot, or --robot's
    } else {
      description = arm::model::load_robot(robot, arm::model::robot_search_path(robots_dir));
    }
    // Each value is named where it came from: the flag given, else the scenario's key.
    opt.validate(description.model, [&](const std::string& key) {
      std::string flag = flag_of(key);
      const CLI::Option* o = app.get_option_no_throw(flag);
      if ((o != nullptr && o->count() > 0) || !loaded) return flag;
      return fmt::format("{}: key 'controller.{}'", scenario, key);
    });
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-controller: error: {}\n", e.what());
    return 2;
  }
  lcm::LCM lcm(lcm_url);
  if (!lcm.good()) {
    fmt::print(stderr, "arm-controller: error: cannot open LCM at '{}'; check --lcm-url\n",
               lcm_url.empty() ? "the default URL" : lcm_url);
    return 2;
  }
  std::unique_ptr<arm::controller::ControllerNode> node;
  try {
    node = std::make_unique<arm::controller::ControllerNode>(lcm, description, opt);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-controller: error: {}\n", e.what());
    return 2;
  }
  return arm::messages::run_until_signalled(*node);
}

int main(int argc, char** argv) {
  try {
    return run_controller(argc, argv);
  } catch (const std::exception& e) {
    std::fputs("arm-controller: error: ", stderr);
    std::fputs(e.what(), stderr);
    std::fputs("\n", stderr);
  } catch (...) {
    std::fputs("arm-controller: error: unknown exception\n", stderr);
  }
  return 3;
}
