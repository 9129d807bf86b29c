// armctl: talks to a running system over LCM.
//   armctl status                                  the plant's state and the controller's status
//   armctl laws [LAW] [--plugin libmylaw.so]       laws and their parameters (the registry)
//   armctl select computed_torque --gain kp=100 --gain kd=20 [--at 2.0] [--validate]
//   armctl deactivate
//   armctl set-point 0.1,-0.5,0,-2,0,1.6,0.8       a fixed joint reference (ARM_REFERENCE)
//   armctl pause | resume | step 10 | reset        sim control of the plant
//   armctl goal 0.5,0.2,0.4 --obstacle sphere:0.45,0,0.45,0.1 [--method navigation]
//                                                  a planning request to arm-planner
//   armctl objective task.yaml                     a task objective straight to the controller
//   armctl --arm PREFIX status                     an arm of arm-launch --arms, found in the
//                                                  directory of running arms (its own URL)
// Every request waits for its answer (the controller's status, the plant's next states, or a
// refusal) and says, naming the channel, when nothing answers within --timeout. Exit codes: 0
// done, 1 refused, 2 bad usage, 3 nothing answered (or the bus failed).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm/messages/command_line.hpp"
#include "arm/messages/message_auth.hpp"
#include "arm_directory.hpp"
#include "bus.hpp"
#include "commands.hpp"
#include "plugin_option.hpp"

namespace arm::armctl {
namespace {

int run_armctl(int argc, char** argv) {
  CLI::App app{"armctl: the command line for a running system (plant and controller on LCM)."};
  app.require_subcommand(1);
  std::string url, prefix;
  double timeout = 2.0;
  app.add_option("--lcm-url", url,
                 "LCM URL (default: LCM_DEFAULT_URL); inside a launcher namespace: ip netns exec "
                 "NS armctl --lcm-url 'udpm://239.255.76.67:7667?ttl=0' ...");
  app.add_option("--prefix", prefix, "channel prefix of the arm (default: the first arm heard)");
  std::string arm_prefix;
  app.add_option("--arm", arm_prefix,
                 "find the arm with this prefix in the directory of running arms (ARM_DIRECTORY "
                 "on --lcm-url, which arm-launch --arms publishes) and talk to it on its own URL");
  app.add_option("--timeout", timeout, "[s] how long to wait for an answer")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  std::string auth_key_file;
  app.add_option("--auth-key", auth_key_file,
                 "key file (64 hex digits, mode 600): sign selections with it, for a controller "
                 "with authentication on");

  auto* status = app.add_subcommand("status", "the plant's state and the controller's status");
  auto* laws = app.add_subcommand("laws", "list the laws and their parameters");
  std::string law_filter;
  laws->add_option("law", law_filter, "only this law");
  std::vector<std::string> plugins;
  arm::controller::add_plugin_option(*laws, plugins,
                                     "Its laws are listed beside the built-in ones");
  auto* select = app.add_subcommand("select", "swap the controller to a law (hot-swap)");
  std::string law;
  std::vector<std::string> gains;
  std::optional<double> at;
  bool validate = false, update = false, sim_clock = false;
  select->add_option("law", law, "registry name (armctl laws)")->required();
  select->add_option("--gain", gains, "name=value, repeatable (kp=20, kd[1]=0.5)");
  select->add_option("--at", at, "[s] sim time at which the controller applies it (default: now)")
      ->check(CLI::NonNegativeNumber);
  select->add_flag("--validate", validate, "only validate (ACTION_VALIDATE_ONLY): nothing swaps");
  select->add_flag("--update", update, "new parameters for the active law (ACTION_UPDATE_PARAMS)");
  select->add_flag("--sim-clock", sim_clock,
                   "with --at: the controller runs lockstep (state time = sim time), so send at "
                   "once without waiting for a state, e.g. before the plant starts");
  auto* deactivate = app.add_subcommand("deactivate", "stop the active law (commands go unarmed)");
  auto* set_point = app.add_subcommand("set-point", "a fixed joint reference for the controller");
  std::vector<double> q;
  set_point->add_option("q", q, "[rad] one value per joint, comma separated")
      ->required()
      ->delimiter(',')
      ->allow_extra_args(false);
  auto* pause = app.add_subcommand("pause", "stop the plant's sim time");
  auto* resume = app.add_subcommand("resume", "continue the plant's sim time");
  auto* step = app.add_subcommand("step", "while paused: advance N steps");
  int steps = 1;
  step->add_option("n", steps, "steps (>= 1)")->check(CLI::PositiveNumber);
  auto* reset = app.add_subcommand("reset", "the plant back to its initial state");
  auto* payload = app.add_subcommand(
      "payload", "a point mass on the plant's last body (replaces the previous one; 0 removes it)");
  double payload_mass = 0.0;
  std::vector<double> payload_com{0.0, 0.0, 0.0};
  payload->add_option("mass", payload_mass, "[kg] payload mass (>= 0)")->required();
  payload->add_option("--com", payload_com, "[m] x,y,z in the last body's frame (default 0,0,0)")
      ->delimiter(',')
      ->expected(3);
  GoalRequest goal_request;
  auto* goal = app.add_subcommand(
      "goal",
      "a planning request to arm-planner: goal, obstacles, method (the obstacles replace "
      "the planner's; to move the goal or add an obstacle, send the whole request again)");
  goal->add_option("position", goal_request.request.position,
                   "[m] goal x,y,z of the tool, base frame")
      ->delimiter(',');
  goal->add_option("--joint", goal_request.request.q,
                   "[rad] a joint goal (with a position: a posture)")
      ->delimiter(',');
  goal->add_option("--obstacle", goal_request.obstacles,
                   "sphere:x,y,z,r | box:x,y,z,sx,sy,sz | cylinder:x,y,z,r,length [m], repeatable");
  goal->add_option("--method", goal_request.request.method, "objective | navigation")
      ->capture_default_str();
  goal->add_option("--param", goal_request.request.params, "name=value of the method, repeatable");
  goal->add_option("--tool-link", goal_request.request.tool_link,
                   "link of the tool point (default: the end effector)");
  goal->add_option("--time-limit", goal_request.request.time_limit, "[s] planning budget")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  goal->add_flag("--plan-only", goal_request.request.plan_only, "plan and report; publish nothing");
  auto* objective = app.add_subcommand(
      "objective", "a task objective file (YAML) straight to the controller's ARM_OBJECTIVE");
  std::string objective_file, objective_robot;
  objective->add_option("file", objective_file, "objective YAML (see docs in the README)")
      ->required()
      ->check(CLI::ExistingFile);
  objective->add_option(
      "--robot", objective_robot,
      "robot the objective is for (default: the shipped robot named like the prefix)");
  if (const auto rc = arm::messages::parse_command_line(app, "armctl", argc, argv)) return *rc;
  if (laws->parsed()) {
    const auto registry = arm::controller::load_plugin_option(plugins, "armctl");
    if (!registry) return kUsage;
    return cmd_laws(law_filter, *registry);
  }
  if (validate && update)
    throw Failure(kUsage, "select: --validate and --update exclude each other");
  if (!arm_prefix.empty()) {
    if (!prefix.empty()) throw Failure(kUsage, "--arm and --prefix exclude each other");
    try {
      const auto entry =
          arm::directory::find_arm(arm::directory::read_directory(url, timeout), arm_prefix);
      url = entry.lcm_url;
      prefix = entry.prefix;
    } catch (const std::runtime_error& e) {
      throw Failure(kSilent, fmt::format("--arm {}: {}", arm_prefix, e.what()));
    }
  }
  Bus bus(url, prefix, timeout);
  if (!auth_key_file.empty()) {
    auto key = arm::messages::load_auth_key(auth_key_file);
    if (auto* error = std::get_if<std::string>(&key))
      throw Failure(kUsage, "--auth-key: " + *error);
    bus.auth_key() = std::get<arm::messages::AuthKey>(key);
  }
  if (status->parsed()) return cmd_status(bus);
  if (select->parsed()) {
    int action = controller_select_t::ACTION_SELECT;
    if (validate) action = controller_select_t::ACTION_VALIDATE_ONLY;
    if (update) action = controller_select_t::ACTION_UPDATE_PARAMS;
    if (sim_clock && !at) throw Failure(kUsage, "select: --sim-clock needs --at");
    return cmd_select(bus, action, law, gains, at, sim_clock);
  }
  if (deactivate->parsed())
    return cmd_select(bus, controller_select_t::ACTION_DEACTIVATE, "", {}, {}, false);
  if (set_point->parsed()) return cmd_set_point(bus, q);
  if (pause->parsed()) return cmd_sim(bus, sim_control_t::ACTION_PAUSE, 0);
  if (resume->parsed()) return cmd_sim(bus, sim_control_t::ACTION_RESUME, 0);
  if (step->parsed()) return cmd_sim(bus, sim_control_t::ACTION_STEP, steps);
  if (reset->parsed()) return cmd_sim(bus, sim_control_t::ACTION_RESET, 0);
  if (payload->parsed()) return cmd_payload(bus, payload_mass, payload_com);
  if (goal->parsed()) return cmd_goal(bus, goal_request);
  if (objective->parsed()) return cmd_objective(bus, objective_file, objective_robot);
  return kUsage;
}

}  // namespace
}  // namespace arm::armctl

int main(int argc, char** argv) {
  try {
    return arm::armctl::run_armctl(argc, argv);
  } catch (const arm::armctl::Failure& e) {
    std::fprintf(stderr, "armctl: error: %s\n", e.what());
    return e.code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armctl: error: %s\n", e.what());
  }
  return arm::armctl::kSilent;
}
