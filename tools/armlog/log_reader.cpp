#include "log_reader.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

#include "arm/messages/legacy_fingerprints.hpp"
#include "big_endian.hpp"

namespace arm::armlog {

namespace {

constexpr std::int32_t kMaxChannelLength = 1000;  // exclusive; LCM's eventlog.c uses the same
constexpr std::size_t kScanBlock = 1 << 16;

constexpr std::array<std::uint8_t, 4> kMagicBytes = {0xED, 0xA1, 0xDA, 0x01};

// The number an event after `n` must have. Wraps at INT64_MAX (a number no log reaches; a
// corrupted one may): then no event can follow, and signed overflow is avoided.
std::int64_t successor(std::int64_t n) {
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(n) + 1u);
}

}  // namespace

LogReader::LogReader(const std::string& path, bool skip_damaged)
    : path_(path), skip_(skip_damaged) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    throw InputError(fmt::format("cannot open log file '{}': {}", path, std::strerror(errno)));
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(fmt::format("cannot read log file '{}': not a regular file", path));
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
  if (size_ > 0) {
    void* m = mmap(nullptr, static_cast<std::size_t>(size_), PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) {
      const int e = errno;
      ::close(fd);
      throw InputError(fmt::format("cannot map log file '{}': {}", path, std::strerror(e)));
    }
    map_ = static_cast<const std::uint8_t*>(m);
    madvise(m, static_cast<std::size_t>(size_), MADV_SEQUENTIAL);
  }
  ::close(fd);
}

LogReader::~LogReader() {
  if (map_ != nullptr) munmap(const_cast<std::uint8_t*>(map_), static_cast<std::size_t>(size_));
}

bool LogReader::read_at(std::uint64_t at, void* out, std::size_t n) {
  if (at > size_ || n > size_ - at) return false;
  if (n > 0) std::memcpy(out, map_ + at, n);
  return true;
}

bool LogReader::header_at(std::uint64_t at, Header& h) {
  std::array<std::uint8_t, kEventHeaderSize> b{};
  if (!read_at(at, b.data(), b.size())) return false;
  h.magic = be32(b.data());
  h.number = static_cast<std::int64_t>(be64(b.data() + 4));
  h.timestamp = static_cast<std::int64_t>(be64(b.data() + 12));
  h.channel_length = static_cast<std::int32_t>(be32(b.data() + 20));
  h.data_length = static_cast<std::int32_t>(be32(b.data() + 24));
  return true;
}

bool LogReader::magic_at(std::uint64_t at) {
  std::array<std::uint8_t, 4> b{};
  return read_at(at, b.data(), b.size()) && b == kMagicBytes;
}

std::string LogReader::check_event(std::uint64_t at, const Header& h, bool check_magic,
                                   bool exact_number, std::int64_t expected_number,
                                   std::string* channel) {
  if (check_magic && h.magic != kEventMagic)
    return fmt::format("bad magic 0x{:08X} (an event starts with 0x{:08X})", h.magic, kEventMagic);
  if (exact_number && h.number != expected_number) {
    return fmt::format("event number {}, expected {} (one more than the previous event's)",
                       h.number, expected_number);
  }
  if (!exact_number && h.number < expected_number) {
    return fmt::format("event number {} is below {}", h.number, expected_number);
  }
  if (h.channel_length <= 0 || h.channel_length >= kMaxChannelLength) {
    return fmt::format("channel length {} is outside 1..{}", h.channel_length,
                       kMaxChannelLength - 1);
  }
  if (h.data_length < 0) return fmt::format("negative data length {}", h.data_length);
  const std::uint64_t need = kEventHeaderSize + static_cast<std::uint64_t>(h.channel_length) +
                             static_cast<std::uint64_t>(h.data_length);
  if (at + need > size_) {
    return fmt::format(
        "truncated: the event needs {} bytes (channel {}, data {}) but the file has {} left (cut "
        "short, or a corrupted length)",
        need, h.channel_length, h.data_length, size_ - at);
  }
  std::string name(static_cast<std::size_t>(h.channel_length), '\0');
  if (!read_at(at + kEventHeaderSize, name.data(), name.size()))
    return "read error in the channel name";
  for (std::size_t i = 0; i < name.size(); ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c > 0x7e) {
      return fmt::format("channel name has the non-printable byte 0x{:02X} at position {}", c, i);
    }
  }
  if (channel != nullptr) {
    if (std::string bad = check_boundary(at, h, need); !bad.empty()) return bad;
    *channel = std::move(name);
  }
  return "";
}

// The event must end where the next one starts, at the end of the file, or where a truncated
// magic begins. Where the next event's magic or number is damaged but this event's lengths are
// right, this event is fine and the next one is reported.
std::string LogReader::check_boundary(std::uint64_t at, const Header& h, std::uint64_t need) {
  const std::uint64_t end = at + need;
  const std::uint64_t left = size_ - end;
  const auto bad_length = [&] {
    return fmt::format(
        "the event's lengths (channel {}, data {}) do not end at an event boundary (byte offset "
        "{}): "
        "a corrupted length",
        h.channel_length, h.data_length, end);
  };
  if (left == 0) return "";
  if (left < 4) {
    std::array<std::uint8_t, 4> b{};
    if (!read_at(end, b.data(), static_cast<std::size_t>(left)) ||
        !std::equal(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(left), kMagicBytes.begin()))
      return bad_length();
    return "";
  }
  const bool magic = magic_at(end);
  if (left < kEventHeaderSize) return magic ? "" : bad_length();
  Header next;
  if (!header_at(end, next)) return bad_length();
  if (magic && next.number == successor(h.number)) return "";
  if (magic) {
    // A magic with the wrong number: either this event's length swallowed events (then the
    // real next event starts inside its data), or the next event's number is damaged.
    return embedded_event(at + kEventHeaderSize + static_cast<std::uint64_t>(h.channel_length), end,
                          successor(h.number))
               ? bad_length()
               : "";
  }
  const bool plausible = next.number == successor(h.number) && next.channel_length > 0 &&
                         next.channel_length < kMaxChannelLength && next.data_length >= 0;
  return plausible ? "" : bad_length();
}

bool LogReader::embedded_event(std::uint64_t from, std::uint64_t to, std::int64_t number) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(to - from));
  if (b.size() < 12 || !read_at(from, b.data(), b.size())) return false;
  for (std::size_t i = 0; i + 12 <= b.size(); ++i) {
    if (std::equal(kMagicBytes.begin(), kMagicBytes.end(),
                   b.begin() + static_cast<std::ptrdiff_t>(i)) &&
        static_cast<std::int64_t>(be64(b.data() + i + 4)) == number)
      return true;
  }
  return false;
}

void LogReader::record(std::uint64_t at, std::string reason) {
  damage_.push_back(Damage{at, delivered_, std::move(reason), 0});
}

bool LogReader::resync(std::uint64_t from) {
  std::vector<std::uint8_t> block(kScanBlock + 3);
  for (std::uint64_t base = from; base + 4 <= size_; base += kScanBlock) {
    const std::size_t n =
        static_cast<std::size_t>(std::min<std::uint64_t>(kScanBlock + 3, size_ - base));
    if (!read_at(base, block.data(), n)) break;
    for (std::size_t i = 0; i + 4 <= n && i < kScanBlock; ++i) {
      if (!std::equal(kMagicBytes.begin(), kMagicBytes.end(),
                      block.begin() + static_cast<std::ptrdiff_t>(i)))
        continue;
      const std::uint64_t at = base + i;
      Header h;
      std::string channel;
      if (!header_at(at, h)) continue;
      if (!check_event(at, h, true, false, have_number_ ? successor(last_number_) : 0, &channel)
               .empty())
        continue;
      pos_ = at;
      damage_.back().resume_offset = at;
      resynced_ = true;
      return true;
    }
  }
  pos_ = size_;
  damage_.back().resume_offset = size_;
  return false;
}

bool LogReader::next(Event& event) {
  while (!stopped_ && pos_ < size_) {
    const std::uint64_t at = pos_;
    std::string bad;
    Header h;
    std::string channel;
    if (size_ - at < kEventHeaderSize) {
      bad = fmt::format("truncated: {} bytes left, an event header needs {}", size_ - at,
                        kEventHeaderSize);
    } else if (!header_at(at, h)) {
      bad = "read error";
    } else {
      bad = check_event(at, h, true, !resynced_, have_number_ ? successor(last_number_) : 0,
                        &channel);
    }
    if (bad.empty()) {
      event.number = h.number;
      event.timestamp = h.timestamp;
      event.offset = at;
      event.channel = std::move(channel);
      event.data.resize(static_cast<std::size_t>(h.data_length));
      const std::uint64_t data_at =
          at + kEventHeaderSize + static_cast<std::uint64_t>(h.channel_length);
      if (h.data_length > 0 && !read_at(data_at, event.data.data(), event.data.size())) {
        bad = "read error in the data";
      } else {
        (void)messages::upgrade_legacy_message(event.data);
        event.index = delivered_++;
        pos_ = data_at + static_cast<std::uint64_t>(h.data_length);
        last_number_ = h.number;
        have_number_ = true;
        resynced_ = false;
        return true;
      }
    }
    record(at, std::move(bad));
    if (!skip_ || !resync(at + 1)) {
      stopped_ = true;
      return false;
    }
  }
  return false;
}

std::string describe(const std::string& path, const Damage& d) {
  std::string rest = "; reading stopped there (--skip-damaged reads on)";
  if (d.resume_offset > d.offset) {
    rest = fmt::format("; skipped to byte offset {}", d.resume_offset);
  }
  return fmt::format(
      "damaged log '{}': at byte offset {} (event #{}, counting complete events from 0): {}; {} "
      "complete events before it{}",
      path, d.offset, d.event_index, d.reason, d.event_index, rest);
}

}  // namespace arm::armlog
