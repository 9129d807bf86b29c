// The live viewer: one arm's channels on an LCM bus to the page, the page's controls back onto
// the bus as the requests armctl sends. The bus thread (whoever calls lcm.handle(): arm-viewer's
// main loop, or arm-sim's plant loop) only decodes and keeps the newest; a sender thread pushes
// to the page at a frame rate; the server's threads read the page's commands and publish them
// (LCM's publish is safe from another thread for udpm:// and memq://).
#pragma once

#include <atomic>
#include <condition_variable>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "arm/controller/registry.hpp"
#include "arm/messages/message_auth.hpp"
#include "feed.hpp"
#include "page_commands.hpp"
#include "requests.hpp"
#include "web_server.hpp"

namespace arm::viewer {

struct LiveBridgeOptions {
  std::string prefix;                         ///< the arm's channel prefix, e.g. "panda"
  WebServerOptions server;                    ///< port, web root, libraries
  std::optional<messages::AuthKey> auth_key;  ///< sign selections (--auth-key)
  double frame_period = 1.0 / 30.0;           ///< [s] between pushes to the page
  /// The laws the page offers to swap to: the controller's (arm-viewer --plugin, a scenario's
  /// controller.plugins in arm-sim); null = default_registry().
  std::shared_ptr<const controller::Registry> laws;
};

class LiveBridge {
 public:
  /// Subscribes to <prefix>/.* on `lcm` and starts serving; throws ServerError.
  LiveBridge(lcm::LCM& lcm, std::unique_ptr<ArmGeometry> geometry, LiveBridgeOptions options);
  ~LiveBridge();
  LiveBridge(const LiveBridge&) = delete;
  LiveBridge& operator=(const LiveBridge&) = delete;

  [[nodiscard]] int port() const { return server_->port(); }
  /// "arm-viewer: http://127.0.0.1:PORT/ (live, panda/*)".
  [[nodiscard]] std::string banner() const;
  /// Counts: messages shown, malformed, page commands sent and refused.
  [[nodiscard]] std::string summary_line() const;

 private:
  void on_bus(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_open(ClientId client);
  void on_text(ClientId client, const std::string& text);
  void publish(const BusRequest& request);
  void sender_loop();

  lcm::LCM& lcm_;
  LiveBridgeOptions options_;
  Feed feed_;
  PageInput input_{ViewerMode::kLive};
  std::mutex publish_mutex_;  // guards stamper_ and the publish itself
  requests::RequestStamper stamper_;
  std::atomic<long> commands_sent_{0};
  lcm::Subscription* subscription_ = nullptr;
  std::mutex stop_mutex_;
  std::condition_variable stop_cv_;
  bool stop_ = false;
  std::unique_ptr<WebServer> server_;
  std::thread sender_;
};

}  // namespace arm::viewer
