// arm-scenario: checks scenario files and reports runs from their logs.
//   arm-scenario check launch/scenarios/*.yaml          one line per file: OK or the error
//   arm-scenario check x.yaml --json                    what the launcher needs, as JSON
//   arm-scenario report x.yaml run.lcm                  summary + the file's expect: checks
//   arm-scenario report x.yaml run.lcm --prefix x_3 --set-point 0.3   one arm of many (the
//       launcher's --arms): its channels, and the set point its controller was started with
// report exits 0 when every expectation is met, 1 when one is not, 2 on bad input.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm/messages/command_line.hpp"
#include "run_report.hpp"

static int run_tool(int argc, char** argv) {
  CLI::App app{"Checks scenario files, and reports a run of one from its LCM log."};
  app.require_subcommand(1);
  std::string robots_dir;
  app.add_option("--robots-dir", robots_dir, "extra directory to search for robot files");
  auto* check = app.add_subcommand("check", "validate scenario files");
  std::vector<std::string> files;
  bool json = false;
  check->add_option("files", files, "scenario YAML files")->required();
  check->add_flag("--json", json, "print the scenario's settings as JSON (one file)");
  auto* report = app.add_subcommand("report", "summary and expect: checks of a run from its log");
  std::string scenario_file, log;
  double duration = 0.0;
  report->add_option("scenario", scenario_file, "scenario YAML file")->required();
  report->add_option("log", log, "LCM log of the run")->required();
  report
      ->add_option("--duration", duration,
                   "[s] the run's duration, if it was not the scenario's (launcher --duration)")
      ->check(CLI::PositiveNumber);
  std::string prefix;
  std::vector<double> set_point;
  report->add_option("--prefix", prefix,
                     "the run's channel prefix, if it was not the scenario's (one arm of "
                     "arm-launch --arms: <prefix>_<i>)");
  report
      ->add_option(
          "--set-point", set_point,
          "[rad] q1,q2,...: the set point the controller was started with, if it was not "
          "the scenario's (arm-controller --set-point); later set_point events still apply")
      ->delimiter(',');
  if (const auto rc = arm::messages::parse_command_line(app, "arm-scenario", argc, argv))
    return *rc;
  if (check->parsed()) {
    if (json && files.size() != 1) {
      fmt::print(stderr, "arm-scenario: error: --json takes one file\n");
      return 2;
    }
    int bad = 0;
    for (const auto& f : files) {
      try {
        const arm::launch::Scenario s = arm::launch::load_scenario(f, robots_dir);
        if (json) {
          nlohmann::json j;
          j["file"] = s.file;
          j["name"] = s.name;
          j["description"] = s.description;
          j["cites"] = s.cites;
          j["robot"] = s.robot_description.model.name;
          j["robot_file"] = s.robot_description.file.string();
          j["actuators_assumed"] = s.robot_description.actuators_assumed;
          j["dof"] = s.dof();
          j["prefix"] = s.channel_prefix();
          j["clock"] = !s.clock                                    ? ""
                       : *s.clock == arm::launch::Clock::kLockstep ? "lockstep"
                                                                   : "realtime";
          j["duration"] = s.duration;
          j["dt"] = s.plant.dt;
          j["law"] = s.controller.law;
          // controller.plugins as absolute files: the launcher passes them on (arm-viewer
          // --plugin), from whatever directory it starts that program in.
          j["plugins"] = nlohmann::json::array();
          for (const auto& p : s.controller.plugins)
            j["plugins"].push_back(std::filesystem::absolute(p).string());
          j["events"] = s.events.size();
          j["expectations"] = s.expect.count();
          fmt::print("{}\n", j.dump());
        } else {
          fmt::print("{}: OK ({}, robot {}{}, {} s, {} events, {} expectations)\n", f, s.name,
                     s.robot_description.model.name,
                     s.robot_description.actuators_assumed ? " (actuator data ASSUMED)" : "",
                     s.duration, s.events.size(), s.expect.count());
        }
      } catch (const std::exception& e) {
        fmt::print(stderr, "arm-scenario: error: {}\n", e.what());
        ++bad;
      }
    }
    return bad == 0 ? 0 : 2;
  }
  arm::launch::Scenario s;
  arm::launch::RunReport r;
  try {
    s = arm::launch::load_scenario(scenario_file, robots_dir);
    if (duration > 0.0) s.duration = duration;
    if (!prefix.empty()) s.prefix = prefix;
    if (!set_point.empty()) {
      if (static_cast<int>(set_point.size()) != s.dof()) {
        fmt::print(stderr,
                   "arm-scenario: error: --set-point has {} values, but robot '{}' of {} has {} "
                   "joints\n",
                   set_point.size(), s.robot_description.model.name, scenario_file, s.dof());
        return 2;
      }
      for (std::size_t i = 0; i < set_point.size(); ++i) {
        if (!std::isfinite(set_point[i])) {
          fmt::print(stderr, "arm-scenario: error: --set-point value {} ({}) is not finite\n",
                     i + 1, set_point[i]);
          return 2;
        }
      }
      s.controller.set_point = set_point;
    }
    r = arm::launch::read_run(s, log);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-scenario: error: {}\n", e.what());
    return 2;
  }
  fmt::print("{}", arm::launch::format_summary(s, r));
  const auto checks = arm::launch::check_expectations(s, r);
  int failed = 0;
  for (const auto& c : checks) {
    fmt::print("  expect {}: {} ({})\n", c.pass ? "PASS" : "FAIL", c.name, c.detail);
    failed += c.pass ? 0 : 1;
  }
  if (failed == 0) {
    fmt::print("scenario {}: all {} expectations met\n", s.name, checks.size());
    return 0;
  }
  fmt::print("scenario {}: {} of {} expectations NOT met\n", s.name, failed, checks.size());
  return 1;
}

int main(int argc, char** argv) {
  try {
    return run_tool(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arm-scenario: error: %s\n", e.what());
  }
  return 3;
}
