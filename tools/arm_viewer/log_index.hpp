// A time index over an LCM log, built once when the viewer opens it: for every event of one
// arm, its byte offset, its channel and its sim time, so that a seek is a binary search and a
// read at an offset, never a scan. An event's sim time is that of the newest ARM_STATE at or
// before it in the log (its own sim_utime for a state; never decreasing, so a log with a plant
// restart stays ordered). The log is read with armlog's LogReader, which stops at nothing it
// cannot trust: damaged stretches are skipped and counted.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace arm::viewer {

class LogIndexError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class LogIndex {
 public:
  struct Entry {
    std::uint64_t offset = 0;  ///< byte offset of the event in the file
    double t = 0.0;            ///< [s] sim time (see above)
    int name = 0;              ///< index into names()
  };

  /// Indexes the events of `prefix` (empty: the first arm with an ARM_STATE); throws
  /// LogIndexError when the file cannot be read or holds no state of that arm.
  LogIndex(const std::string& path, const std::string& prefix);
  ~LogIndex();
  LogIndex(const LogIndex&) = delete;
  LogIndex& operator=(const LogIndex&) = delete;

  [[nodiscard]] const std::string& prefix() const { return prefix_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
  [[nodiscard]] const std::vector<std::string>& names() const { return names_; }
  /// Entry indices of one channel name (e.g. "ARM_STATE") in log order; empty if none.
  [[nodiscard]] const std::vector<std::size_t>& of(const std::string& name) const;
  [[nodiscard]] double start() const { return start_; }  ///< [s] first state's sim time
  [[nodiscard]] double end() const { return end_; }      ///< [s] last state's sim time
  [[nodiscard]] std::size_t damaged_stretches() const { return damaged_; }

  /// How many entries have t <= time (the events shown at that time).
  [[nodiscard]] std::size_t count_until(double time) const;
  /// The last entry of `name` among the first `count` entries.
  [[nodiscard]] std::optional<std::size_t> last_of(const std::string& name,
                                                   std::size_t count) const;
  /// The payload of entry i, read at its offset (an earlier message version's fingerprint
  /// replaced by the current one, as LogReader delivers it).
  [[nodiscard]] std::vector<std::uint8_t> payload(std::size_t i) const;

 private:
  std::string path_, prefix_;
  int fd_ = -1;
  std::vector<Entry> entries_;
  std::vector<std::string> names_;
  std::map<std::string, std::vector<std::size_t>> by_name_;
  double start_ = 0.0, end_ = 0.0;
  std::size_t damaged_ = 0;
};

}  // namespace arm::viewer
