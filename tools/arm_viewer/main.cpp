// arm-viewer: the browser's view of a running system or of a log.
//   arm-viewer --prefix panda [--port 8080] [--lcm-url URL] [--netns NS]     live
//   arm-viewer --log run.lcm [--port 8080]                                  replay with seek
//   arm-viewer --arm PREFIX [--netns NS]     live, an arm of arm-launch --arms (the arm directory)
//   arm-viewer --prefix panda --plugin ./libmylaw.so        the page also offers the plugin's laws
// Serves the page and its WebSocket on 127.0.0.1 only. --netns opens the bus inside a network
// namespace (the launcher's) and still serves on the host's loopback, where a browser is.
// Exit codes: 0 stopped by a signal, 2 bad usage or input, 3 the bus or the server failed.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "arm/messages/command_line.hpp"
#include "arm/messages/message_auth.hpp"
#include "arm/messages/network_namespace.hpp"
#include "arm/messages/node_support.hpp"
#include "arm/model/loaders.hpp"
#include "arm_directory.hpp"
#include "live_bridge.hpp"
#include "page_files.hpp"
#include "plugin_option.hpp"
#include "replay_bridge.hpp"

namespace {

constexpr int kUsage = 2, kFailed = 3;

std::atomic<bool> g_stop{false};

std::unique_ptr<arm::viewer::ArmGeometry> geometry_for(const std::string& robot,
                                                       const std::string& robots_dir) {
  try {
    auto d = arm::model::load_robot(robot, arm::model::robot_search_path(robots_dir));
    return std::make_unique<arm::viewer::ArmGeometry>(std::move(d.model));
  } catch (const std::exception& e) {
    fmt::print(stderr,
               "arm-viewer: warning: no geometry for robot '{}' ({}); the page shows plots but "
               "no arm (--robot names the robot file)\n",
               robot, e.what());
    return nullptr;
  }
}

// The first arm heard on the bus (ARM_STATE or CONTROLLER_STATUS), as armctl finds it. Its
// subscription stays: in LCM 1.3.1 the first one makes the receive socket, in the namespace
// the caller is in (see arm/messages/network_namespace.hpp), and the finder ignores everything once
// it has a prefix.
struct PrefixFinder {
  std::string prefix;
  void on(const lcm::ReceiveBuffer* /*rbuf*/, const std::string& ch) {
    const auto slash = ch.rfind('/');
    if (!prefix.empty() || slash == std::string::npos || slash == 0) return;
    const std::string name = ch.substr(slash + 1);
    if (name == "ARM_STATE" || name == "CONTROLLER_STATUS") prefix = ch.substr(0, slash);
  }
};

std::string detect_prefix(lcm::LCM& lcm, PrefixFinder& finder, double timeout) {
  const double end = arm::messages::steady_seconds() + timeout;
  while (finder.prefix.empty() && !g_stop && arm::messages::steady_seconds() < end) {
    if (lcm.handleTimeout(50) < 0) break;
  }
  return finder.prefix;
}

void wait_for_signal() {
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
}

}  // namespace

static int run_viewer(int argc, char** argv) {
  CLI::App app{
      "arm-viewer: a live 3D view, plots and controls of a running system in the browser, or a "
      "log replayed with seek (http://127.0.0.1:PORT/)."};
  std::string url, prefix, robot, robots_dir, log_path, netns, web_root, modules_dir, key_file;
  int port = 8080;
  double timeout = 10.0;
  app.add_option("--lcm-url", url, "LCM URL (default: LCM_DEFAULT_URL)");
  app.add_option("--prefix", prefix, "the arm's channel prefix (default: the first arm heard)");
  std::string arm_prefix;
  app.add_option("--arm", arm_prefix,
                 "find the arm with this prefix in the directory of running arms (ARM_DIRECTORY "
                 "on --lcm-url, which arm-launch --arms publishes) and show it from its own URL");
  app.add_option("--robot", robot, "robot for the geometry (default: the prefix)");
  app.add_option("--robots-dir", robots_dir, "extra directory to search for robot files");
  app.add_option("--port", port, "port on 127.0.0.1 (0: any free port)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  app.add_option("--log", log_path, "replay this LCM log instead of a live bus")
      ->check(CLI::ExistingFile);
  app.add_option("--netns", netns,
                 "open the bus inside this network namespace (arm-launch's); the page is still "
                 "served on this host's 127.0.0.1");
  app.add_option("--auth-key", key_file, "key file: sign selections (controller with --auth-key)");
  app.add_option("--timeout", timeout, "[s] how long to wait for an arm when --prefix is not given")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  std::vector<std::string> plugins;
  arm::controller::add_plugin_option(
      app, plugins,
      "Its laws are offered on the page's law list beside the built-in ones (give the plugins "
      "the controller loaded)");
  app.add_option("--web-root", web_root, "the page's files (default: the source tree's)");
  app.add_option("--modules-dir", modules_dir,
                 "node_modules with three and uplot (default: tools/arm_viewer/node_modules)");
  if (const auto rc = arm::messages::parse_command_line(app, "arm-viewer", argc, argv)) return *rc;
  if (!prefix.empty() && !arm::messages::valid_channel_prefix(prefix)) {
    fmt::print(stderr, "arm-viewer: error: --prefix '{}' is not a channel prefix\n", prefix);
    return kUsage;
  }
  const auto laws = arm::controller::load_plugin_option(plugins, "arm-viewer");
  if (!laws) return kUsage;
  arm::messages::install_stop_handler([](void*) { g_stop = true; }, nullptr);
  const auto server = arm::viewer::page_server_options(port, web_root, modules_dir);

  if (!log_path.empty()) {
    std::unique_ptr<arm::viewer::LogIndex> index;
    try {
      index = std::make_unique<arm::viewer::LogIndex>(log_path, prefix);
    } catch (const arm::viewer::LogIndexError& e) {
      fmt::print(stderr, "arm-viewer: error: {}\n", e.what());
      return kUsage;
    }
    auto geometry = geometry_for(robot.empty() ? index->prefix() : robot, robots_dir);
    arm::viewer::ReplayBridgeOptions options;
    options.server = server;
    arm::viewer::ReplayBridge bridge(std::move(index), std::move(geometry), options);
    fmt::print(stderr, "{}\n", bridge.banner());
    std::fflush(stderr);
    wait_for_signal();
    fmt::print(stderr, "{}\n", bridge.summary_line());
    return 0;
  }

  if (!arm_prefix.empty()) {
    if (!prefix.empty()) {
      fmt::print(stderr, "arm-viewer: error: --arm and --prefix exclude each other\n");
      return kUsage;
    }
    std::string problem;
    arm::messages::in_network_namespace(netns, [&] {
      try {
        const auto entry = arm::directory::find_arm(
            arm::directory::read_directory(url, std::max(timeout, 1.0)), arm_prefix);
        url = entry.lcm_url;
        prefix = entry.prefix;
        if (robot.empty()) robot = entry.robot;
      } catch (const std::runtime_error& e) {
        problem = e.what();
      }
    });
    if (!problem.empty()) {
      fmt::print(stderr, "arm-viewer: error: --arm {}: {}\n", arm_prefix, problem);
      return kFailed;
    }
    fmt::print(stderr, "arm-viewer: arm {} is on {} (the arm directory)\n", prefix, url);
  }
  arm::viewer::LiveBridgeOptions options;
  options.server = server;
  options.laws = laws;
  if (!key_file.empty()) {
    auto key = arm::messages::load_auth_key(key_file);
    if (const auto* error = std::get_if<std::string>(&key)) {
      fmt::print(stderr, "arm-viewer: error: --auth-key: {}\n", *error);
      return kUsage;
    }
    options.auth_key = std::get<arm::messages::AuthKey>(key);
  }
  std::unique_ptr<lcm::LCM> lcm;
  PrefixFinder finder;
  finder.prefix = prefix;
  // Inside the namespace: the bus and its receive socket (made by the first subscription).
  arm::messages::in_network_namespace(netns, [&] {
    lcm = std::make_unique<lcm::LCM>(url);
    if (!lcm->good()) return;
    lcm->subscribe(".*", &PrefixFinder::on, &finder);
    (void)lcm->getFileno();
  });
  if (!lcm->good()) {
    fmt::print(stderr, "arm-viewer: error: cannot open LCM at '{}'\n",
               url.empty() ? "the default URL" : url);
    return kFailed;
  }
  if (prefix.empty()) {
    fmt::print(stderr, "arm-viewer: waiting up to {} s for an arm on the bus (--prefix)\n",
               timeout);
    prefix = detect_prefix(*lcm, finder, timeout);
  }
  if (prefix.empty()) {
    fmt::print(stderr,
               "arm-viewer: error: no arm answered within {} s: is the system running "
               "on this --lcm-url{}?\n",
               timeout, netns.empty() ? "" : " and --netns");
    return kFailed;
  }
  options.prefix = prefix;
  arm::viewer::LiveBridge bridge(*lcm, geometry_for(robot.empty() ? prefix : robot, robots_dir),
                                 options);
  fmt::print(stderr, "{}\n", bridge.banner());
  std::fflush(stderr);
  while (!g_stop) {
    if (lcm->handleTimeout(100) < 0) {
      if (g_stop) break;  // the signal interrupted the wait
      fmt::print(stderr, "arm-viewer: error: LCM handle failed\n");
      return kFailed;
    }
  }
  fmt::print(stderr, "{}\n", bridge.summary_line());
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run_viewer(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arm-viewer: error: %s\n", e.what());
  }
  return kFailed;
}
