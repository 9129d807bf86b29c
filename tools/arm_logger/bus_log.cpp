#include "bus_log.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace arm::logger {

namespace {

// LogFile opens in its constructor; refuse an existing file first so that nothing already
// recorded is truncated by mistake.
const std::string& checked_path(const std::string& path, const BusLogOptions& options) {
  if (options.queue_capacity <= 0) {
    throw std::runtime_error(fmt::format("queue capacity {} is not a positive number of messages",
                                         options.queue_capacity));
  }
  std::error_code ec;
  if (!options.overwrite && std::filesystem::exists(path, ec)) {
    throw std::runtime_error(
        fmt::format("'{}' exists; give another file or overwrite it with -f", path));
  }
  return path;
}

}  // namespace

BusLog::BusLog(lcm::LCM& lcm, const std::string& path, const BusLogOptions& options)
    : lcm_(lcm), path_(path), file_(checked_path(path, options), "w") {
  if (!file_.good()) {
    throw std::runtime_error(fmt::format("cannot open '{}' for writing", path));
  }
  subscription_ = lcm_.subscribe(options.channel, &BusLog::on_message, this);
  if (subscription_ == nullptr) {
    throw std::runtime_error(
        fmt::format("cannot subscribe to channel regex '{}'", options.channel));
  }
  subscription_->setQueueCapacity(options.queue_capacity);
}

BusLog::~BusLog() {
  if (subscription_ != nullptr) lcm_.unsubscribe(subscription_);
  flush();
}

bool BusLog::flush() {
  FILE* f = file_.getFilePtr();
  return f != nullptr && std::fflush(f) == 0;
}

void BusLog::on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  (void)write(channel, rbuf->data, rbuf->data_size);
}

bool BusLog::write(const std::string& channel, const void* data, std::size_t size) {
  lcm::LogEvent ev{};
  ev.eventnum = events_;
  ev.timestamp = std::chrono::duration_cast<std::chrono::microseconds>(
                     std::chrono::system_clock::now().time_since_epoch())
                     .count();
  ev.channel = channel;
  ev.datalen = static_cast<std::int32_t>(size);
  ev.data = const_cast<void*>(data);  // LogFile only reads it
  if (file_.writeEvent(&ev) == 0) {
    ++events_;
    bytes_ += static_cast<long long>(size);
    return true;
  }
  ++failures_;
  return false;
}

std::string BusLog::summary() const {
  return fmt::format("wrote {} events ({} bytes) to {}{}", events_, bytes_, path_,
                     failures_ > 0 ? fmt::format(" ({} writes failed)", failures_) : "");
}

}  // namespace arm::logger
