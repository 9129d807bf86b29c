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
    : path_(path), options_(options), file_(checked_path(path, options), "w") {
  if (!file_.good()) {
    throw std::runtime_error(fmt::format("cannot open '{}' for writing", path));
  }
  add_bus(lcm);
}

void BusLog::add_bus(lcm::LCM& lcm) {
  lcm::Subscription* sub = lcm.subscribe(options_.channel, &BusLog::on_message, this);
  if (sub == nullptr) {
    throw std::runtime_error(
        fmt::format("cannot subscribe to channel regex '{}'", options_.channel));
  }
  sub->setQueueCapacity(options_.queue_capacity);
  subscriptions_.emplace_back(&lcm, sub);
}

BusLog::~BusLog() {
  for (auto& [lcm, sub] : subscriptions_) lcm->unsubscribe(sub);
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
