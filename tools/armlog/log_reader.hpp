// Reading LCM event logs (the lcm-logger format) without trusting them.
//
// The format (LCM's eventlog.c): a sequence of events, each
//   int32 magic 0xEDA1DA01, int64 event number, int64 timestamp [us], int32 channel length,
//   int32 data length, channel bytes (no terminator), data bytes
// all big-endian. There is no checksum and no file header.
//
// Why not lcm::LogFile::readNextEvent: LCM 1.3.1's reader skips any garbage up to the next magic
// without saying so, returns NULL both at the end of the file and on a truncated event, and gives
// no byte offsets. This reader stops at the first event it cannot trust and says where and why:
//   - fewer bytes left than the event needs (truncated; also a corrupted length);
//   - a bad magic, a channel length outside 1..999 (LCM's own bound), a negative data length;
//   - an event number that is not the previous one + 1, or a first event not numbered 0
//     (lcm-logger numbers the events of each file 0, 1, 2, ...);
//   - a channel name with bytes outside printable ASCII;
//   - an event whose lengths do not end at the next event (or at the end of the file).
// A payload that is not the type its channel carries is not log damage (a node may have sent it;
// classify() in message_types.hpp reports it as a malformed message). A payload of an earlier
// version of a message that the current one reads unchanged (a renamed field) is delivered with
// the current fingerprint (arm/messages/legacy_fingerprints.hpp), so every reader of logs reads
// old logs as new ones.
// With skip_damaged it resynchronises at the next plausible event instead of stopping.
// A changed timestamp, or a changed but still printable channel byte, cannot be detected.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace arm::armlog {

/// Bad input from the person (missing file, bad option): exit status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint32_t kEventMagic = 0xEDA1DA01u;
inline constexpr std::size_t kEventHeaderSize = 28;  // magic, number, timestamp, two lengths

struct Event {
  std::int64_t number = 0;     ///< the log's event number
  std::int64_t index = 0;      ///< 0-based position among the complete events delivered
  std::int64_t timestamp = 0;  ///< [us] log time (when the logger received it)
  std::uint64_t offset = 0;    ///< byte offset of its magic in the file
  std::string channel;
  std::vector<std::uint8_t> data;
};

struct Damage {
  std::uint64_t offset = 0;      ///< byte offset where the damage starts
  std::int64_t event_index = 0;  ///< complete events delivered before it (= its 0-based index)
  std::string reason;
  /// skip_damaged: where reading resumed (the file size if no event followed); else 0 (stopped)
  std::uint64_t resume_offset = 0;
};

class LogReader {
 public:
  /// Throws InputError if the file cannot be opened.
  LogReader(const std::string& path, bool skip_damaged);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  /// The next complete event; false at the end of the file, or at damage unless skip_damaged.
  bool next(Event& event);

  [[nodiscard]] const std::vector<Damage>& damage() const { return damage_; }
  [[nodiscard]] std::uint64_t size() const { return size_; }
  [[nodiscard]] std::uint64_t offset() const { return pos_; }
  [[nodiscard]] std::int64_t events() const { return delivered_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] bool stopped() const { return stopped_; }

 private:
  struct Header {
    std::uint32_t magic = 0;
    std::int64_t number = 0, timestamp = 0;
    std::int32_t channel_length = 0, data_length = 0;
  };
  bool read_at(std::uint64_t at, void* out, std::size_t n);
  bool header_at(std::uint64_t at, Header& h);
  /// "" if a plausible event starts at `at` (magic aside when check_magic is false).
  std::string check_event(std::uint64_t at, const Header& h, bool check_magic, bool exact_number,
                          std::int64_t expected_number, std::string* channel);
  bool magic_at(std::uint64_t at);
  std::string check_boundary(std::uint64_t at, const Header& h, std::uint64_t need);
  bool embedded_event(std::uint64_t from, std::uint64_t to, std::int64_t number);
  bool resync(std::uint64_t from);
  void record(std::uint64_t at, std::string reason);

  std::string path_;
  const std::uint8_t* map_ = nullptr;  // the file, mapped read-only
  std::uint64_t size_ = 0;
  std::uint64_t pos_ = 0;
  std::int64_t delivered_ = 0;
  std::int64_t last_number_ = 0;
  std::vector<Damage> damage_;
  bool have_number_ = false;
  bool skip_ = false;
  bool resynced_ = false;  // the next event follows skipped bytes: its number may jump
  bool stopped_ = false;
};

/// "damaged log x.lcm: at byte offset 123 (event #4): ...; 4 complete events before it".
std::string describe(const std::string& path, const Damage& d);

}  // namespace arm::armlog
