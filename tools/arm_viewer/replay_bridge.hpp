// Replay in the viewer: a log's events of one arm to the page on a replay clock (sim time) that
// the page moves: seek, play at a speed, pause, step state by state. A seek rebuilds what the
// page shows at that time from the index (the newest status, task, trajectory, state and
// report at or before it, and the plots' last seconds), so it costs a few reads, not a scan.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "feed.hpp"
#include "log_index.hpp"
#include "page_commands.hpp"
#include "web_server.hpp"

namespace arm::viewer {

struct ReplayBridgeOptions {
  WebServerOptions server;
  double frame_period = 1.0 / 30.0;   ///< [s] wall time between frames
  double history = 10.0;              ///< [s] of sim time in the plots after a seek
  std::size_t history_samples = 400;  ///< states in that history, evenly spaced
};

class ReplayBridge {
 public:
  ReplayBridge(std::unique_ptr<LogIndex> index, std::unique_ptr<ArmGeometry> geometry,
               ReplayBridgeOptions options);
  ~ReplayBridge();
  ReplayBridge(const ReplayBridge&) = delete;
  ReplayBridge& operator=(const ReplayBridge&) = delete;

  [[nodiscard]] int port() const { return server_->port(); }
  [[nodiscard]] std::string banner() const;
  [[nodiscard]] std::string summary_line() const;

 private:
  struct Clock {
    double t = 0.0;      ///< [s] sim time shown
    double speed = 1.0;  ///< sim seconds per wall second
    bool playing = false;
    bool jumped = true;  ///< rebuild the page's view at t (a seek, or the first frame)
    long version = 0;    ///< bumped on every change, so the page is told
  };

  void on_open(ClientId client);
  void on_text(ClientId client, const std::string& text);
  void player_loop();
  /// The page's view at count_until(t) events, built from the index.
  nlohmann::json rebuild(std::size_t count);
  /// The events in [from, to) as they happen (streams: only the newest).
  nlohmann::json advance(std::size_t from, std::size_t to);
  nlohmann::json clock_json(const Clock& c, std::size_t count) const;
  void ingest(std::size_t entry);

  std::unique_ptr<LogIndex> index_;
  ReplayBridgeOptions options_;
  Feed feed_;
  PageInput input_{ViewerMode::kReplay};
  std::mutex mutex_;  // guards clock_ and stop_
  std::condition_variable wake_;
  Clock clock_;
  bool stop_ = false;
  std::unique_ptr<WebServer> server_;
  std::thread player_;
};

}  // namespace arm::viewer
