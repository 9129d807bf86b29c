// BusLog: writes the messages of an LCM bus to an LCM event log (lcm-logger's format), stamped
// with the wall clock, from a subscription with a deep receive queue.
// Why not lcm-logger: LCM 1.3.1 drops a message when its subscription already holds 30 undelivered
// ones, and lcm-logger has no option to raise that. A lockstep run or a burst of late commands
// overflowed it on a loaded two-core machine (a fifth to a third of the states lost, while the
// nodes, which read with 1000-deep queues, lost none). The same class logs arm-sim's memq:// bus.
#pragma once

#include <cstddef>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <utility>
#include <vector>

namespace arm::logger {

struct BusLogOptions {
  std::string channel = ".*";   ///< LCM channel regex (the whole name must match)
  int queue_capacity = 100000;  ///< [messages] undelivered messages LCM holds before it drops
  bool overwrite = false;       ///< replace an existing file (lcm-logger's -f)
};

/// Subscribes on construction; every dispatched message becomes one event. Not copyable: LCM
/// holds a pointer to it. add_bus() records further buses (one LCM URL per arm) into the same
/// file; the caller dispatches every bus from one thread (the writes are not locked).
class BusLog {
 public:
  /// Throws std::runtime_error naming the file when it exists (without overwrite) or cannot be
  /// opened, and naming the option when the queue capacity is not positive.
  BusLog(lcm::LCM& lcm, const std::string& path, const BusLogOptions& options = {});
  ~BusLog();
  BusLog(const BusLog&) = delete;
  BusLog& operator=(const BusLog&) = delete;

  [[nodiscard]] long events() const { return events_; }
  [[nodiscard]] long long bytes() const { return bytes_; }
  [[nodiscard]] long failures() const { return failures_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  /// Subscribes to the same channels on another bus (kept by reference; it must outlive this).
  /// Throws std::runtime_error if the subscription fails.
  void add_bus(lcm::LCM& lcm);
  /// Writes one event that did not come from the bus (the log's provenance_t, before the bus is
  /// first dispatched), stamped like the others; false (and counted in failures()) if the write
  /// failed.
  bool write(const std::string& channel, const void* data, std::size_t size);
  /// Flushes the file's buffer to the kernel; false if that failed.
  bool flush();
  /// "wrote N events (B bytes) to PATH", plus the failed writes when there were any.
  [[nodiscard]] std::string summary() const;

 private:
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  std::string path_;
  BusLogOptions options_;
  lcm::LogFile file_;
  std::vector<std::pair<lcm::LCM*, lcm::Subscription*>> subscriptions_;
  long events_ = 0;
  long long bytes_ = 0;
  long failures_ = 0;
};

}  // namespace arm::logger
