// arm-directory: publishes the directory of running arms (messages/arm_directory_t.lcm) on
// ARM_DIRECTORY of one well-known LCM URL, every --period seconds, until SIGINT or SIGTERM.
//   arm-directory [--lcm-url URL] [--period S] [-q] --arm 'PREFIX URL ROBOT NODES'...
// arm-launch --arms starts it next to the plants; armctl, arm-viewer and arm-logger --arm read it.
// Exit codes: 0 stopped by a signal, 2 bad usage, 3 the bus failed.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "arm/messages/command_line.hpp"
#include "arm/messages/node_support.hpp"
#include "arm_directory.hpp"

namespace {

constexpr int kUsage = 2, kBus = 3;

int usage_error(const std::string& what) {
  fmt::print(stderr, "arm-directory: error: {} (arm-directory --help shows the options)\n", what);
  return kUsage;
}

std::int64_t wall_utime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int run_directory(int argc, char** argv) {
  CLI::App app{
      "arm-directory: publishes the directory of running arms (prefix, LCM URL, robot, nodes) on "
      "ARM_DIRECTORY, every --period seconds"};
  std::string url;
  double period = 0.5;
  bool quiet = false;
  std::vector<std::string> arms;
  app.add_option("--lcm-url", url,
                 "the directory's LCM URL (default: LCM_DEFAULT_URL or LCM's default, "
                 "udpm://239.255.76.67:7667?ttl=0)");
  app.add_option("--period", period, "[s] wall time between two rounds of the whole directory")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--arm", arms,
                 "one arm: 'PREFIX URL ROBOT NODES' (four words; NODES comma-separated, "
                 "program@namespace), repeatable, in the arms' order")
      ->required();
  app.add_flag("-q,--quiet", quiet, "print nothing but errors");
  if (const auto rc = arm::messages::parse_command_line(app, "arm-directory", argc, argv))
    return *rc;

  std::vector<arm_msgs::arm_directory_t> entries;
  for (const std::string& a : arms) {
    std::istringstream in(a);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    if (words.size() != 4) {
      return usage_error(fmt::format(
          "--arm '{}': give four words, 'PREFIX URL ROBOT NODES' (got {})", a, words.size()));
    }
    arm_msgs::arm_directory_t m{};
    m.num_arms = static_cast<std::int32_t>(arms.size());
    m.index = static_cast<std::int32_t>(entries.size());
    m.prefix = words[0];
    m.lcm_url = words[1];
    m.robot = words[2];
    m.nodes = words[3];
    if (const std::string p = arm::directory::entry_problem(m); !p.empty())
      return usage_error(fmt::format("--arm '{}': {}", a, p));
    for (const auto& e : entries) {
      if (e.prefix == m.prefix)
        return usage_error(fmt::format("--arm: prefix '{}' given twice", m.prefix));
    }
    entries.push_back(m);
  }
  arm::messages::install_stop_handler(nullptr, nullptr);
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    fmt::print(stderr, "arm-directory: error: cannot open LCM URL {}\n",
               arm::directory::describe_url(url));
    return kBus;
  }
  const std::int64_t sender = arm::messages::random_session_id();
  if (!quiet) {
    // "session" in the banner: arm-launch waits for it (its start banner).
    fmt::print(stderr, "arm-directory: session {:x}: {} arm(s) on {} of {} every {} s\n", sender,
               entries.size(), arm::directory::kChannel, arm::directory::describe_url(url), period);
    std::fflush(stderr);
  }
  std::int64_t seq = 0, rounds = 0;
  int rc = 0;
  while (!arm::messages::stop_signalled()) {
    for (auto& m : entries) {
      m.utime = wall_utime();
      m.sender_id = sender;
      m.seq = seq++;
      m.round = rounds;
      if (lcm.publish(arm::directory::kChannel, &m) != 0) {
        fmt::print(stderr, "arm-directory: error: publishing on {} failed\n",
                   arm::directory::describe_url(url));
        rc = kBus;
        break;
      }
    }
    if (rc != 0) break;
    ++rounds;
    const double until = arm::messages::steady_seconds() + period;
    while (!arm::messages::stop_signalled()) {
      const double left = until - arm::messages::steady_seconds();
      if (left <= 0.0) break;
      std::this_thread::sleep_for(std::chrono::duration<double>(std::min(left, 0.05)));
    }
  }
  arm::messages::remove_stop_handler();
  if (!quiet) fmt::print(stderr, "arm-directory: {} round(s), {} message(s)\n", rounds, seq);
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run_directory(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-directory: error: {}\n", e.what());
    return 1;
  }
}
