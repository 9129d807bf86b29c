#include "log_index.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstring>

#include "arm/messages/decode.hpp"
#include "arm/messages/legacy_fingerprints.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "log_reader.hpp"

namespace arm::viewer {

namespace {

std::uint32_t big_endian32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

}  // namespace

LogIndex::LogIndex(const std::string& path, const std::string& prefix)
    : path_(path), prefix_(prefix) {
  try {
    armlog::LogReader reader(path, /*skip_damaged=*/true);
    armlog::Event ev;
    std::map<std::string, int> name_index;
    double t = 0.0;
    bool have_state = false;
    while (reader.next(ev)) {
      const auto slash = ev.channel.rfind('/');
      if (slash == std::string::npos || slash == 0) continue;
      const std::string p = ev.channel.substr(0, slash), name = ev.channel.substr(slash + 1);
      if (prefix_.empty() && name == "ARM_STATE") prefix_ = p;  // the first arm heard
      if (p != prefix_) continue;
      if (name == "ARM_STATE") {
        const auto s = messages::decode<arm_msgs::arm_state_t>(ev.data.data(),
                                                               static_cast<int>(ev.data.size()));
        if (s) {
          t = std::max(t, static_cast<double>(s->sim_utime) * 1e-6);
          if (!have_state) start_ = t;
          have_state = true;
          end_ = t;
        }
      }
      auto [it, added] = name_index.try_emplace(name, static_cast<int>(names_.size()));
      if (added) names_.push_back(name);
      by_name_[name].push_back(entries_.size());
      entries_.push_back({ev.offset, t, it->second});
    }
    damaged_ = reader.damage().size();
    if (!have_state) {
      throw LogIndexError(fmt::format("{}: no {}ARM_STATE in the log (--prefix?)", path,
                                      prefix_.empty() ? "<prefix>/" : prefix_ + "/"));
    }
  } catch (const armlog::InputError& e) {
    throw LogIndexError(e.what());
  }
  // Events before the first state are shown at the start.
  for (auto& e : entries_) e.t = std::max(e.t, start_);
  fd_ = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw LogIndexError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
}

LogIndex::~LogIndex() {
  if (fd_ >= 0) close(fd_);
}

const std::vector<std::size_t>& LogIndex::of(const std::string& name) const {
  static const std::vector<std::size_t> none;
  const auto it = by_name_.find(name);
  return it == by_name_.end() ? none : it->second;
}

std::size_t LogIndex::count_until(double time) const {
  const auto it = std::upper_bound(entries_.begin(), entries_.end(), time,
                                   [](double t, const Entry& e) { return t < e.t; });
  return static_cast<std::size_t>(it - entries_.begin());
}

std::optional<std::size_t> LogIndex::last_of(const std::string& name, std::size_t count) const {
  const auto& list = of(name);
  const auto it = std::lower_bound(list.begin(), list.end(), count);
  if (it == list.begin()) return std::nullopt;
  return *(it - 1);
}

std::vector<std::uint8_t> LogIndex::payload(std::size_t i) const {
  // The event at this offset passed LogReader's checks when indexed: header (magic, number,
  // timestamp, channel length, data length; big-endian), channel, data.
  const Entry& e = entries_.at(i);
  std::array<std::uint8_t, armlog::kEventHeaderSize> header{};
  if (pread(fd_, header.data(), header.size(), static_cast<off_t>(e.offset)) !=
      static_cast<ssize_t>(header.size()))
    throw LogIndexError(fmt::format("{}: cannot read the event at byte {}", path_, e.offset));
  const std::uint32_t channel_length = big_endian32(header.data() + 20);
  const std::uint32_t data_length = big_endian32(header.data() + 24);
  std::vector<std::uint8_t> data(data_length);
  const auto at = static_cast<off_t>(e.offset + header.size() + channel_length);
  if (data_length > 0 &&
      pread(fd_, data.data(), data.size(), at) != static_cast<ssize_t>(data.size()))
    throw LogIndexError(fmt::format("{}: cannot read the event at byte {}", path_, e.offset));
  (void)messages::upgrade_legacy_message(data);  // as LogReader does
  return data;
}

}  // namespace arm::viewer
