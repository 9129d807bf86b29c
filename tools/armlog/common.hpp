// What every armlog subcommand shares: exit codes, the checked scan over a log, progress lines.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "lcm_schema.hpp"
#include "log_reader.hpp"
#include "message_types.hpp"

namespace arm::armlog {

inline constexpr int kExitOk = 0;
inline constexpr int kExitMismatch = 1;  ///< resim / replay-controller found a difference
inline constexpr int kExitInput = 2;     ///< bad input: missing file, bad option, unknown field
inline constexpr int kExitDamaged = 3;   ///< the log is damaged (and --skip-damaged was not given)

/// Prints "armlog <label>: ..." on `err` once a command has run for more than a second, then
/// about once a second.
class Progress {
 public:
  Progress(std::ostream& err, std::string label, bool enabled = true);
  /// `what`: e.g. "12000 events, 3.1 of 10.0 MB (31 %)"; the rate is added.
  void update(std::int64_t events, std::uint64_t bytes, std::uint64_t total_bytes,
              const std::string& extra = "");
  [[nodiscard]] double elapsed() const;

 private:
  std::ostream& err_;
  std::string label_;
  std::chrono::steady_clock::time_point start_, last_;
  bool enabled_;
  bool printed_ = false;
};

/// The event's message as JSON through its messages/*.lcm definition. The event was already
/// classified (decoded by lcm-gen's code), so a failure here is armlog's bug: std::logic_error
/// naming the event and channel.
Json decode_classified(const LcmStruct& type, const Event& e);

struct ScanOptions {
  bool skip_damaged = false;
  std::string label;  ///< subcommand name for progress lines
  bool progress = true;
};

struct ScanResult {
  std::string path;
  std::int64_t events = 0;  ///< complete events delivered
  std::uint64_t bytes = 0;  ///< file size
  std::vector<Damage> damage;
  bool stopped_early = false;  ///< on_event returned false
};

/// Reads a log event by event; every complete event goes to `on_event` with its classification
/// (a malformed payload has c.problem set; return false to stop). Damage stops the scan unless
/// skip_damaged. Throws InputError if the file cannot be opened.
using EventHandler = std::function<bool(const Event&, const Classified&)>;
ScanResult scan_log(const std::string& path, const ScanOptions& options,
                    const EventHandler& on_event, std::ostream& err,
                    const std::function<std::string()>& progress_extra = nullptr);

/// Prints each damage on `err`; returns kExitDamaged if there was damage and it was not skipped,
/// else kExitOk (a note is printed for skipped damage).
int report_damage(const ScanResult& r, bool skip_damaged, std::ostream& err);

/// The malformed messages (Classified::problem set: what a node refuses before using it) among
/// those a command needs (resim's states, replay-controller's states, commands, references).
struct MalformedSeen {
  std::int64_t count = 0;
  std::int64_t first_event = -1;
  std::uint64_t first_offset = 0;
  std::string first_channel, first_problem;
  bool first_earlier_version = false;  ///< the first is of an earlier message version
  void note(const Event& e, const Classified& c);
};

/// report_damage, and then the malformed messages the command needed, as info reports them: a
/// log the command cannot use whole is damaged for it (kExitDamaged unless skip_damaged).
int report_damage(const ScanResult& r, bool skip_damaged, std::ostream& err,
                  const MalformedSeen& malformed);

/// Compiles a channel regex (ECMAScript, whole-name match); throws InputError naming the option.
struct ChannelFilter {
  explicit ChannelFilter(const std::string& pattern, const std::string& option = "--channel");
  [[nodiscard]] bool matches(const std::string& channel) const;
  std::string pattern;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// The channel prefixes ("arm1") of the ARM_STATE channels in a list of channel names.
std::vector<std::string> state_prefixes(const std::vector<std::string>& channels);

}  // namespace arm::armlog
