#include "common.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <regex>
#include <stdexcept>

namespace arm::armlog {

Progress::Progress(std::ostream& err, std::string label, bool enabled)
    : err_(err),
      label_(std::move(label)),
      start_(std::chrono::steady_clock::now()),
      last_(start_),
      enabled_(enabled) {}

double Progress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(std::int64_t events, std::uint64_t bytes, std::uint64_t total_bytes,
                      const std::string& extra) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since_start = std::chrono::duration<double>(now - start_).count();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  if (since_start < 1.0 || (printed_ && since_last < 1.0)) return;
  last_ = now;
  printed_ = true;
  const double mb = static_cast<double>(bytes) / 1e6;
  const double total = static_cast<double>(total_bytes) / 1e6;
  fmt::print(
      err_,
      "armlog {}: {} events, {:.1f} of {:.1f} MB ({:.0f} %), {:.0f} events/s, {:.1f} MB/s{}{}\n",
      label_, events, mb, total, total > 0 ? 100.0 * mb / total : 100.0,
      static_cast<double>(events) / since_start, mb / since_start, extra.empty() ? "" : ", ",
      extra);
}

ScanResult scan_log(const std::string& path, const ScanOptions& options,
                    const EventHandler& on_event, std::ostream& err,
                    const std::function<std::string()>& progress_extra) {
  LogReader reader(path, options.skip_damaged);
  Progress progress(err, options.label, options.progress);
  ScanResult r;
  r.path = path;
  r.bytes = reader.size();
  Event e;
  std::int64_t seen = 0;
  while (reader.next(e)) {
    const Classified c = classify(e.channel, e.data.data(), e.data.size());
    if (!on_event(e, c)) {
      r.stopped_early = true;
      break;
    }
    if ((++seen & 1023) == 0) {
      progress.update(reader.events(), reader.offset(), reader.size(),
                      progress_extra ? progress_extra() : "");
    }
  }
  r.events = reader.events();
  r.damage = reader.damage();
  return r;
}

int report_damage(const ScanResult& r, bool skip_damaged, std::ostream& err) {
  for (const Damage& d : r.damage) fmt::print(err, "armlog: {}\n", describe(r.path, d));
  if (r.damage.empty()) return kExitOk;
  if (skip_damaged) {
    fmt::print(err,
               "armlog: skipped {} damaged part(s) (--skip-damaged); {} complete events read\n",
               r.damage.size(), r.events);
    return kExitOk;
  }
  return kExitDamaged;
}

void MalformedSeen::note(const Event& e, const Classified& c) {
  if (count++ > 0) return;
  first_event = e.index;
  first_offset = e.offset;
  first_channel = e.channel;
  first_problem = c.problem;
  first_earlier_version = c.earlier_version;
}

int report_damage(const ScanResult& r, bool skip_damaged, std::ostream& err,
                  const MalformedSeen& malformed) {
  const int damaged = report_damage(r, skip_damaged, err);
  if (malformed.count == 0) return damaged;
  if (malformed.first_earlier_version) {
    fmt::print(err,
               "armlog: log '{}' was recorded with earlier message versions: {} messages the "
               "command needs do not decode, the first on {} at event #{} (byte offset {}): {}{}\n",
               r.path, malformed.count, malformed.first_channel, malformed.first_event,
               malformed.first_offset, malformed.first_problem,
               skip_damaged ? "; skipped (--skip-damaged)" : "");
    return skip_damaged ? damaged : kExitDamaged;
  }
  fmt::print(err,
             "armlog: damaged log '{}': {} malformed messages the command needs (the nodes refuse "
             "them), the first on {} at event #{} (byte offset {}): {}{}\n",
             r.path, malformed.count, malformed.first_channel, malformed.first_event,
             malformed.first_offset, malformed.first_problem,
             skip_damaged ? "; skipped (--skip-damaged)" : "");
  return skip_damaged ? damaged : kExitDamaged;
}

struct ChannelFilter::Impl {
  std::regex re;
};

ChannelFilter::ChannelFilter(const std::string& p, const std::string& option)
    : pattern(p), impl_(std::make_shared<Impl>()) {
  try {
    impl_->re = std::regex(p, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    throw InputError(fmt::format("{} '{}' is not a valid regular expression (ECMAScript): {}",
                                 option, p, e.what()));
  }
}

bool ChannelFilter::matches(const std::string& channel) const {
  return std::regex_match(channel, impl_->re);
}

std::vector<std::string> state_prefixes(const std::vector<std::string>& channels) {
  std::vector<std::string> out;
  const std::string suffix = "/ARM_STATE";
  for (const std::string& c : channels) {
    if (c.size() > suffix.size() &&
        c.compare(c.size() - suffix.size(), suffix.size(), suffix) == 0) {
      std::string p = c.substr(0, c.size() - suffix.size());
      if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(std::move(p));
    }
  }
  return out;
}

Json decode_classified(const LcmStruct& type, const Event& e) {
  try {
    return decode_json(type, e.data.data(), e.data.size());
  } catch (const std::exception& x) {
    throw std::logic_error(fmt::format("event #{} on '{}': {} (lcm-gen's decoder accepted it)",
                                       e.index, e.channel, x.what()));
  }
}

}  // namespace arm::armlog
