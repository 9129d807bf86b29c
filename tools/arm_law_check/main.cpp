// arm-law-check: the project's law conformance checks (arm/controller/conformance.hpp) on the
// laws of control-law plugins, one line per law and check, exit 1 when one fails.
//   arm-law-check --plugin ./libbounded_spring_pd.so
//   arm-law-check --plugin ./libmylaws.so --law my_law --check closed_loop --verbose
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "arm/controller/conformance.hpp"
#include "arm/controller/plugin_loader.hpp"
#include "arm/messages/command_line.hpp"
#include "arm/model/loaders.hpp"
#include "plugin_option.hpp"

namespace {

namespace ac = arm::controller;

struct Options {
  std::vector<std::string> plugins, laws, checks;
  std::string robots_dir;
  bool verbose = false;
};

int run(const Options& o) {
  std::vector<ac::LoadedPlugin> loaded;
  const auto registry = ac::load_plugin_option(o.plugins, "arm-law-check", &loaded);
  if (!registry) return 2;
  // Which laws: those named, else every plugin's, else (no plugin) every built-in one.
  std::vector<std::pair<std::string, std::string>> laws;  // name, where it comes from
  const auto origin = [&](const std::string& name) -> std::string {
    for (const auto& p : loaded) {
      if (std::find(p.laws.begin(), p.laws.end(), name) != p.laws.end()) return "plugin " + p.path;
    }
    return "built in";
  };
  if (!o.laws.empty()) {
    laws.reserve(o.laws.size());
    for (const auto& name : o.laws) {
      if (!registry->contains(name)) {
        std::string known;
        for (const auto& n : registry->names()) known += (known.empty() ? "" : ", ") + n;
        fmt::print(stderr, "arm-law-check: error: --law: unknown law '{}'; known laws: {}\n", name,
                   known);
        return 2;
      }
      laws.emplace_back(name, origin(name));
    }
  } else if (!loaded.empty()) {
    for (const auto& p : loaded) {
      for (const auto& name : p.laws) laws.emplace_back(name, "plugin " + p.path);
    }
  } else {
    for (const auto& name : ac::default_registry().names()) laws.emplace_back(name, "built in");
  }
  const auto& all = ac::conformance_checks();
  for (const auto& c : o.checks) {
    if (std::find(all.begin(), all.end(), c) == all.end()) {
      std::string known;
      for (const auto& n : all) known += (known.empty() ? "" : ", ") + n;
      fmt::print(stderr, "arm-law-check: error: --check: unknown check '{}'; checks: {}\n", c,
                 known);
      return 2;
    }
  }
  const std::vector<std::string>& checks = o.checks.empty() ? all : o.checks;
  ac::ConformanceOptions options{arm::model::robot_search_path(o.robots_dir)};
  int passed = 0, failed = 0;
  for (const auto& [name, from] : laws) {
    fmt::print("{} ({})\n", name, from);
    for (const auto& check : checks) {
      const ac::CheckResult r = ac::run_check(*registry, name, check, options);
      fmt::print("  {} {}\n", r.passed ? "PASS" : "FAIL", check);
      for (const auto& f : r.failures) fmt::print("      {}\n", f);
      if (o.verbose) {
        for (const auto& n : r.notes) fmt::print("      ({})\n", n);
      }
      (r.passed ? passed : failed) += 1;
    }
    std::fflush(stdout);
  }
  fmt::print("{} law(s), {} check(s): {} passed, {} failed\n", laws.size(), passed + failed, passed,
             failed);
  return failed == 0 ? 0 : 1;
}

int parse_and_run(int argc, char** argv) {
  CLI::App app{
      "Runs the project's control-law conformance checks (the suite every built-in law passes) "
      "on the laws of control-law plugins: prints PASS or FAIL per law and check, with what "
      "failed, and exits 1 if any check fails (2 on a usage error or a plugin that cannot be "
      "loaded)."};
  Options o;
  ac::add_plugin_option(app, o.plugins, "Without one the built-in laws are checked");
  app.add_option("--law", o.laws,
                 "check only this law (repeatable); default: every law of the plugins");
  app.add_option("--check", o.checks,
                 "run only this check (repeatable): describes_itself, defaults_valid, "
                 "refuses_bad_parameters, bumpless_activation, closed_loop");
  app.add_option("--robots-dir", o.robots_dir,
                 "extra directory to search for the shipped robots the checks run on");
  app.add_flag("--verbose", o.verbose, "also print what each check measured");
  if (const auto rc = arm::messages::parse_command_line(app, "arm-law-check", argc, argv))
    return *rc;
  try {
    return run(o);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-law-check: error: {}\n", e.what());
    return 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return parse_and_run(argc, argv);
  } catch (...) {
    std::fputs("arm-law-check: internal error (please report it with the command line)\n", stderr);
  }
  return 2;
}
