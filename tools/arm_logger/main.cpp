// arm-logger: records an LCM bus to an event log (lcm-logger's format), with a deep receive queue.
//   arm-logger [-q] [-f] [--lcm-url URL]... [--arm PREFIX]... [--all-arms] [--channel REGEX]
//              [--queue-capacity N]
//              [--recv-buf-size BYTES] [--flush-interval S] [--duration S]
//              [--scenario FILE [--robots-dir DIR] [--run-mode TEXT]] FILE
// With --scenario (the launcher gives it) the log's first event is the run's provenance_t
// (scenario, robot and model files, the build), written before anything from the bus.
// Several --lcm-url (one per arm, as arm-launch --arms gives them) are recorded into one file;
// --arm PREFIX and --all-arms find the arms' URLs in the directory of running arms
// (ARM_DIRECTORY, tools/arm_directory) on the first --lcm-url, which is recorded too.
// It takes lcm-logger's place in the launcher and the tests: LCM drops a message when a
// subscription holds 30 undelivered ones and lcm-logger cannot raise that (bus_log.hpp). On
// SIGINT or SIGTERM it writes what LCM has already received, flushes and exits 0.
// Exit codes: 0 done, 2 bad usage or the file cannot be written, 3 the bus failed.
#include <fmt/format.h>
#include <poll.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <optional>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "arm/messages/command_line.hpp"
#include "arm/messages/node_support.hpp"
#include "arm_directory.hpp"
#include "bus_log.hpp"
#include "provenance.hpp"

namespace {

constexpr int kUsage = 2, kBus = 3;

int usage_error(const std::string& what) {
  fmt::print(stderr, "arm-logger: error: {} (arm-logger --help shows the options)\n", what);
  return kUsage;
}

// Waits up to wait_ms for any bus, then handles every bus that has a message: > 0 handled, 0 none
// within the wait (or a signal), < 0 a bus failed. One bus: LCM's own wait.
int dispatch(std::vector<std::unique_ptr<lcm::LCM>>& buses, int wait_ms) {
  if (buses.size() == 1) return buses.front()->handleTimeout(wait_ms);
  std::vector<pollfd> fds;
  fds.reserve(buses.size());
  for (auto& b : buses) fds.push_back(pollfd{b->getFileno(), static_cast<short>(POLLIN), 0});
  const int n = ::poll(fds.data(), fds.size(), wait_ms);
  if (n <= 0) return 0;  // timeout, or EINTR from a signal: the loop checks it
  int handled = 0;
  for (std::size_t i = 0; i < fds.size(); ++i) {
    if ((fds[i].revents & (POLLERR | POLLNVAL)) != 0) return -1;
    if ((fds[i].revents & POLLIN) != 0) {
      if (buses[i]->handle() < 0) return -1;
      ++handled;
    }
  }
  return handled;
}

int run_logger(int argc, char** argv) {
  arm::logger::BusLogOptions opt;
  std::vector<std::string> urls;
  std::vector<std::string> arm_prefixes;
  bool all_arms = false;
  double directory_timeout = 10.0;
  std::string path;
  int recv_buf_size = 8 << 20;
  double flush_interval = 0.1;
  double duration = 0.0;
  bool quiet = false;
  std::string scenario_file, robots_dir, run_mode;
  CLI::App app{"arm-logger: records an LCM bus to an event log (lcm-logger's format)"};
  app.add_option("file", path, "log file to write")->required();
  app.add_option("--lcm-url", urls,
                 "LCM URL to record, repeatable: every bus goes into the one file (default: "
                 "LCM_DEFAULT_URL or LCM's default); with --arm or --all-arms the first is also "
                 "where the arm directory is read");
  app.add_option("--arm", arm_prefixes,
                 "also record this arm's URL, found in the directory of running arms "
                 "(ARM_DIRECTORY, arm-launch --arms); repeatable");
  app.add_flag("--all-arms", all_arms,
               "also record the URL of every arm in the directory of running arms");
  app.add_option("--directory-timeout", directory_timeout,
                 "[s] with --arm or --all-arms: how long to wait for the directory")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("-c,--channel", opt.channel, "channels to record (regex, whole name)")
      ->capture_default_str();
  app.add_option("--queue-capacity", opt.queue_capacity,
                 "[messages] received messages LCM holds for the writer before it drops")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--recv-buf-size", recv_buf_size,
                 "[bytes] kernel receive buffer asked for on a udpm:// URL that names none "
                 "(0 = LCM's default)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--flush-interval", flush_interval, "[s] how often the file is flushed")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--duration", duration, "[s] stop after this long, 0 = until SIGINT/SIGTERM")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--scenario", scenario_file,
                 "the scenario being run: the log's first event is then its provenance "
                 "(<prefix>/PROVENANCE: scenario, robot and model files, the build)");
  app.add_option("--robots-dir", robots_dir,
                 "with --scenario: extra directory to search for robot files (as the nodes got)");
  app.add_option("--run-mode", run_mode,
                 "with --scenario: how the run was started, for the provenance (e.g. 'arm-launch "
                 "--netns, lockstep clock')");
  app.add_flag("-f,--force", opt.overwrite, "overwrite FILE if it exists");
  app.add_flag("-q,--quiet", quiet, "print nothing but errors");
  if (const auto rc = arm::messages::parse_command_line(app, "arm-logger", argc, argv)) return *rc;
  try {
    const std::regex re(opt.channel);
  } catch (const std::regex_error& e) {
    return usage_error(fmt::format("--channel '{}': not a valid regex: {}", opt.channel, e.what()));
  }
  if (scenario_file.empty() && (!robots_dir.empty() || !run_mode.empty())) {
    return usage_error("--robots-dir and --run-mode describe a --scenario; give it too");
  }
  std::optional<arm::launch::Scenario> scenario;
  if (!scenario_file.empty()) {
    try {
      scenario = arm::launch::load_scenario(scenario_file, robots_dir);
    } catch (const std::exception& e) {
      return usage_error(fmt::format("--scenario: {}", e.what()));
    }
  }
  // A signal during start-up is remembered and ends the loop before its first wait.
  arm::messages::install_stop_handler(nullptr, nullptr);
  if (urls.empty()) urls.emplace_back();  // LCM's default
  if (all_arms || !arm_prefixes.empty()) {
    std::vector<arm::directory::Entry> arms;
    try {
      arms = arm::directory::read_directory(urls.front(), directory_timeout);
      if (!all_arms) {
        std::vector<arm::directory::Entry> chosen;
        chosen.reserve(arm_prefixes.size());
        for (const std::string& p : arm_prefixes)
          chosen.push_back(arm::directory::find_arm(arms, p));
        arms = chosen;
      }
    } catch (const std::runtime_error& e) {
      fmt::print(stderr, "arm-logger: error: {}\n", e.what());
      return kBus;
    }
    for (const auto& e : arms) urls.push_back(e.lcm_url);
  }
  std::vector<std::string> unique;
  for (const std::string& u : urls) {
    if (std::find(unique.begin(), unique.end(), u) == unique.end()) unique.push_back(u);
  }
  std::vector<std::unique_ptr<lcm::LCM>> buses;
  for (std::string& u : unique) {
    u = arm::messages::url_with_receive_buffer(u, recv_buf_size);
    buses.push_back(std::make_unique<lcm::LCM>(u));
    if (!buses.back()->good()) {
      fmt::print(stderr, "arm-logger: error: cannot open LCM URL '{}'\n", u);
      return kBus;
    }
  }
  lcm::LCM& lcm = *buses.front();
  std::unique_ptr<arm::logger::BusLog> log;
  try {
    log = std::make_unique<arm::logger::BusLog>(lcm, path, opt);
    for (std::size_t i = 1; i < buses.size(); ++i) log->add_bus(*buses[i]);
  } catch (const std::runtime_error& e) {
    return usage_error(e.what());
  }
  if (scenario) {
    // Before the first dispatch: nothing from the bus is written ahead of it.
    try {
      arm::launch::write_provenance(*log, *scenario, "arm-logger", run_mode);
    } catch (const std::runtime_error& e) {
      return usage_error(e.what());
    }
  }
  if (!quiet) {
    std::string where = unique.front().empty() ? "LCM's default URL" : unique.front();
    if (unique.size() > 1) where += fmt::format(" and {} more URL(s)", unique.size() - 1);
    fmt::print(stderr, "arm-logger: recording '{}' on {} to {}\n", opt.channel, where, path);
  }
  const double t0 = arm::messages::steady_seconds();
  double last_flush = t0;
  const int wait_ms = std::max(1, static_cast<int>(flush_interval * 1000.0 / 2.0));
  int rc = 0;
  while (!arm::messages::stop_signalled()) {
    const double now = arm::messages::steady_seconds();
    if (duration > 0.0 && now - t0 >= duration) break;
    if (dispatch(buses, wait_ms) < 0 && !arm::messages::stop_signalled()) {
      fmt::print(stderr, "arm-logger: error: the LCM bus failed while recording\n");
      rc = kBus;
      break;
    }
    if (now - last_flush >= flush_interval) {
      log->flush();
      last_flush = now;
    }
  }
  // What LCM already received is written before the file closes.
  for (auto& bus : buses) {
    while (bus->handleTimeout(0) > 0) {
    }
  }
  log->flush();
  arm::messages::remove_stop_handler();
  if (!quiet || log->failures() > 0) fmt::print(stderr, "arm-logger: {}\n", log->summary());
  return log->failures() > 0 ? kUsage : rc;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run_logger(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-logger: error: {}\n", e.what());
    return 1;
  }
}
