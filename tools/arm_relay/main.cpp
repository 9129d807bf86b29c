// arm-relay: a fault-injection relay between two LCM buses.
//   arm-relay --from URL_A --to URL_B [--netns-a NS] [--netns-b NS] [--both-ways] [--channel REGEX]
//             [--rule 'REGEX:loss=0.1,delay=0.005,jitter=0.002,duplicate=0.01,reorder=0.05']...
//             [--rule 'REGEX:datagram_loss=0.05'] (a message of F datagrams: lost w.p. 1-0.95^F)
//             [--rules FILE] [--seed N] [--progress SECONDS] [--echo-window SECONDS]
//             [--duration SECONDS] [--queue-capacity N] [--recv-buf-size BYTES]
// Forwards every message on a channel matching --channel from bus A to bus B (and B to A with
// --both-ways) with the reproducible random faults of the first matching rule (see
// fault_model.hpp), and prints per-channel counters at exit (SIGINT, SIGTERM or --duration). Exit
// codes: 0 done, 2 bad usage, 3 the bus failed (or a network namespace could not be entered).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "arm/messages/command_line.hpp"
#include "arm/messages/network_namespace.hpp"
#include "arm/messages/node_support.hpp"
#include "fault_model.hpp"
#include "relay_node.hpp"

namespace {

constexpr int kUsage = 2, kBus = 3;

int usage_error(const std::string& what) {
  fmt::print(stderr, "arm-relay: error: {} (arm-relay --help shows the options)\n", what);
  return kUsage;
}

int run_relay(int argc, char** argv) {
  arm::relay::RelayOptions opt;
  std::vector<std::string> rule_texts;
  std::string rules_file;
  CLI::App app{
      "arm-relay: forwards LCM traffic between two URLs with reproducible random loss, delay, "
      "jitter, "
      "duplication and reordering per channel"};
  app.add_option("--from", opt.url_a, "LCM URL of bus A (its messages go to B)")->required();
  app.add_option("--to", opt.url_b, "LCM URL of bus B")->required();
  app.add_option("--netns-a", opt.netns_a,
                 "open bus A inside this network namespace (an 'ip netns' name or a path)");
  app.add_option("--netns-b", opt.netns_b, "open bus B inside this network namespace");
  app.add_flag("--both-ways", opt.both_ways, "also forward B -> A (own echoes are suppressed)");
  app.add_option("--channel", opt.channel, "channels to forward (regex, whole name)")
      ->capture_default_str();
  app.add_option("--rule", rule_texts,
                 "REGEX:key=value,... with keys loss, datagram_loss (per UDP datagram of LCM's "
                 "fragmentation), delay [s], jitter [s], duplicate, reorder, hold [s]; "
                 "repeatable, first match wins");
  app.add_option("--rules", rules_file, "file of rules, one per line ('#' comments), after --rule")
      ->check(CLI::ExistingFile);
  app.add_option("--seed", opt.seed, "seed of the fault decisions")->capture_default_str();
  app.add_option("--progress", opt.progress, "[s] period of a progress line on stderr, 0 = none")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--echo-window", opt.echo_window,
                 "[s] how long the echo of a forwarded message is expected (--both-ways)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--duration", opt.duration, "[s] stop after this long, 0 = until SIGINT/SIGTERM")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--queue-capacity", opt.queue_capacity,
                 "LCM receive queue per subscription [messages]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--recv-buf-size", opt.recv_buf_size,
                 "[bytes] kernel receive buffer asked for on udpm:// URLs that name none "
                 "(recv_buf_size=; 0 = LCM's default); multi-MB messages need MBs")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  if (const auto rc = arm::messages::parse_command_line(app, "arm-relay", argc, argv)) return *rc;
  if (opt.url_a == opt.url_b && opt.netns_a == opt.netns_b) {
    return usage_error("--from and --to are the same URL '" + opt.url_a +
                       "' in the same network namespace: the relay would receive what it forwards "
                       "(give another port, or --netns-a / --netns-b)");
  }
  for (const auto& [option, name] :
       {std::pair{"--netns-a", opt.netns_a}, {"--netns-b", opt.netns_b}}) {
    if (name.empty()) continue;
    const std::string path = arm::messages::netns_path(name);
    if (!std::filesystem::exists(path)) {
      return usage_error(
          fmt::format("{} '{}': no such network namespace ({})", option, name, path));
    }
  }
  try {
    const std::regex re(opt.channel);
  } catch (const std::regex_error& e) {
    return usage_error(fmt::format("--channel '{}': not a valid regex: {}", opt.channel, e.what()));
  }
  try {
    for (std::size_t i = 0; i < rule_texts.size(); ++i) {
      opt.rules.push_back(arm::relay::parse_rule(rule_texts[i], fmt::format("--rule {}", i + 1)));
    }
    if (!rules_file.empty()) {
      for (auto& r : arm::relay::read_rules_file(rules_file)) opt.rules.push_back(std::move(r));
    }
  } catch (const arm::relay::RuleError& e) {
    return usage_error(e.what());
  }
  // A signal during start-up is remembered and stops the node at once.
  arm::messages::install_stop_handler(nullptr, nullptr);
  try {
    arm::relay::RelayNode node(std::move(opt));
    return arm::messages::run_until_signalled(node);
  } catch (const arm::relay::BusError& e) {
    fmt::print(stderr, "arm-relay: error: {}\n", e.what());
    return kBus;
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run_relay(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-relay: error: {}\n", e.what());
    return kBus;
  }
}
