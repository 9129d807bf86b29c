// armlog info: what ran (the log's provenance_t), channels, counts, rates, time span, sequence
// gaps and lockstep re-sends.
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "arm/messages/decode.hpp"
#include "arm_msgs/provenance_t.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace arm::armlog {

namespace {

// Seq accounting for one (channel, sender_id): the set of seqs seen, kept as disjoint ranges.
struct SenderStats {
  std::int64_t sender_id = 0;
  std::int64_t messages = 0, distinct = 0, resent = 0, out_of_order = 0;
  std::int64_t min_seq = std::numeric_limits<std::int64_t>::max();
  std::int64_t max_seq = std::numeric_limits<std::int64_t>::min();
  std::int64_t first_utime = 0, last_utime = 0;
  std::map<std::int64_t, std::int64_t> ranges;  // first -> last, inclusive

  void add(std::int64_t seq, std::int64_t utime) {
    if (messages == 0) first_utime = utime;
    last_utime = std::max(last_utime, utime);
    ++messages;
    auto next = ranges.upper_bound(seq);
    if (next != ranges.begin()) {
      auto prev = std::prev(next);
      if (prev->second >= seq) {
        ++resent;  // the same seq again: a lockstep re-send
        return;
      }
    }
    ++distinct;
    if (seq < max_seq) ++out_of_order;
    min_seq = std::min(min_seq, seq);
    max_seq = std::max(max_seq, seq);
    auto at = ranges.end();
    if (next != ranges.begin() && std::prev(next)->second == seq - 1) {
      at = std::prev(next);
      at->second = seq;
    } else {
      at = ranges.emplace(seq, seq).first;
    }
    if (next != ranges.end() && next->first == seq + 1) {
      at->second = next->second;
      ranges.erase(next);
    }
  }
  [[nodiscard]] std::int64_t lost() const {
    return distinct == 0 ? 0 : (max_seq - min_seq + 1) - distinct;
  }
};

struct ChannelStats {
  std::string channel;
  std::string type;  // "" until known
  std::int64_t messages = 0, bytes = 0, unknown = 0, malformed = 0;
  std::int64_t first_malformed_event = -1;
  std::uint64_t first_malformed_offset = 0;
  std::string first_malformed;
  std::int64_t first_log = 0, last_log = 0;
  std::vector<SenderStats> senders;  // in order of first appearance
};

// A provenance_t of the log with where it was.
struct ProvenanceSeen {
  std::string channel;
  std::int64_t event = 0;
  arm_msgs::provenance_t m;
};

std::string actuator_words(const arm_msgs::provenance_t& m) {
  return m.actuators_assumed != 0
             ? "actuator data ASSUMED (the defaults for a bare URDF, model/README.md)"
             : "actuator data from the robot file";
}

nlohmann::json provenance_json(const ProvenanceSeen& p, bool texts) {
  const arm_msgs::provenance_t& m = p.m;
  nlohmann::json j = {{"channel", p.channel},
                      {"event_index", p.event},
                      {"utime", m.utime},
                      {"writer", m.writer},
                      {"run_mode", m.run_mode},
                      {"project_version", m.project_version},
                      {"source_revision", m.source_revision},
                      {"build_type", m.build_type},
                      {"scenario_name", m.scenario_name},
                      {"scenario_path", m.scenario_path},
                      {"scenario_sha256", m.scenario_sha256},
                      {"scenario_bytes", m.scenario_text.size()},
                      {"robot_name", m.robot_name},
                      {"robot_path", m.robot_path},
                      {"robot_sha256", m.robot_sha256},
                      {"robot_bytes", m.robot_text.size()},
                      {"actuators_assumed", m.actuators_assumed != 0},
                      {"description_path", m.description_path},
                      {"description_sha256", m.description_sha256}};
  if (texts) {
    j["scenario_text"] = m.scenario_text;
    j["robot_text"] = m.robot_text;
  }
  return j;
}

void print_provenance(std::ostream& out, const std::vector<ProvenanceSeen>& seen,
                      std::int64_t malformed, bool texts) {
  if (seen.empty()) {
    if (malformed > 0) {
      fmt::print(out,
                 "provenance: {} malformed PROVENANCE message{} (see the channel below), none "
                 "readable\n",
                 malformed, malformed == 1 ? "" : "s");
    } else {
      fmt::print(out,
                 "provenance: none in this log (written without the launcher's --scenario, or "
                 "by an older build)\n");
    }
    return;
  }
  for (const ProvenanceSeen& p : seen) {
    const arm_msgs::provenance_t& m = p.m;
    fmt::print(out, "provenance (event #{} on {}, written by {}{}):\n", p.event, p.channel,
               m.writer, m.run_mode.empty() ? "" : "; run: " + m.run_mode);
    fmt::print(out, "  build     lyapunov-arm {}, source revision {}{}\n", m.project_version,
               m.source_revision, m.build_type.empty() ? "" : " (" + m.build_type + ")");
    fmt::print(out, "  scenario  {}: {} ({} bytes, sha256 {})\n", m.scenario_name, m.scenario_path,
               m.scenario_text.size(), m.scenario_sha256);
    fmt::print(out, "  robot     {}: {} ({} bytes, sha256 {}); {}\n", m.robot_name, m.robot_path,
               m.robot_text.size(), m.robot_sha256, actuator_words(m));
    if (m.description_path != m.robot_path) {
      fmt::print(out, "  model     {} (sha256 {})\n", m.description_path, m.description_sha256);
    }
    if (texts) {
      fmt::print(out, "  ---- scenario file {} ----\n{}{}", m.scenario_path, m.scenario_text,
                 m.scenario_text.ends_with('\n') ? "" : "\n");
      fmt::print(out, "  ---- robot file {} ----\n{}{}", m.robot_path, m.robot_text,
                 m.robot_text.ends_with('\n') ? "" : "\n");
      fmt::print(out, "  ---- end of the provenance texts ----\n");
    }
  }
  if (malformed > 0) {
    fmt::print(out, "  and {} malformed PROVENANCE message{} (see the channel below)\n", malformed,
               malformed == 1 ? "" : "s");
  }
}

double rate(std::int64_t count, std::int64_t first_us, std::int64_t last_us) {
  if (count < 2 || last_us <= first_us) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(count - 1) / (static_cast<double>(last_us - first_us) * 1e-6);
}

nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

}  // namespace

int run_info(const InfoOptions& o, std::ostream& out, std::ostream& err) {
  std::vector<ChannelStats> channels;
  std::map<std::string, std::size_t> index;
  std::int64_t first_log = 0, last_log = 0;
  bool any = false;
  std::vector<ProvenanceSeen> provenance;
  std::int64_t provenance_malformed = 0;
  const ScanResult r = scan_log(
      o.log, ScanOptions{o.skip_damaged, "info", true},
      [&](const Event& e, const Classified& c) {
        if (!any) first_log = e.timestamp;
        any = true;
        first_log = std::min(first_log, e.timestamp);
        last_log = std::max(last_log, e.timestamp);
        auto [it, fresh] = index.emplace(e.channel, channels.size());
        if (fresh) {
          channels.emplace_back();
          channels.back().channel = e.channel;
          channels.back().first_log = e.timestamp;
        }
        ChannelStats& ch = channels[it->second];
        ++ch.messages;
        ch.bytes += static_cast<std::int64_t>(e.data.size());
        ch.last_log = std::max(ch.last_log, e.timestamp);
        if (c.type != nullptr && ch.type.empty()) ch.type = std::string(c.type->name);
        // A damaged one (its channel names the type, its payload does not decode) is counted.
        const TypeInfo* t = c.type != nullptr ? c.type : type_by_channel(e.channel);
        const bool is_provenance = t != nullptr && t->name == arm_msgs::provenance_t::getTypeName();
        if (is_provenance && !c.problem.empty()) ++provenance_malformed;
        if (is_provenance && c.problem.empty()) {
          if (auto m = messages::decode<arm_msgs::provenance_t>(e.data.data(),
                                                                static_cast<int>(e.data.size()))) {
            provenance.push_back({e.channel, e.index, std::move(*m)});
          }
        }
        if (!c.problem.empty()) {
          if (ch.malformed++ == 0) {
            ch.first_malformed_event = e.index;
            ch.first_malformed_offset = e.offset;
            ch.first_malformed = c.problem;
          }
          return true;
        }
        if (!c.header) {
          ++ch.unknown;
          return true;
        }
        auto s = std::find_if(ch.senders.begin(), ch.senders.end(), [&](const SenderStats& x) {
          return x.sender_id == c.header->sender_id;
        });
        if (s == ch.senders.end()) {
          ch.senders.emplace_back();
          s = std::prev(ch.senders.end());
          s->sender_id = c.header->sender_id;
        }
        s->add(c.header->seq, c.header->utime);
        return true;
      },
      err);

  if (o.json) {
    nlohmann::json j;
    j["file"] = o.log;
    j["bytes"] = r.bytes;
    j["events"] = r.events;
    j["log_time"] = {{"first_utime", first_log},
                     {"last_utime", last_log},
                     {"span_s", static_cast<double>(last_log - first_log) * 1e-6}};
    j["provenance"] = nlohmann::json::array();
    for (const ProvenanceSeen& p : provenance)
      j["provenance"].push_back(provenance_json(p, o.texts));
    j["provenance_malformed"] = provenance_malformed;
    j["damage"] = nlohmann::json::array();
    for (const Damage& d : r.damage) {
      j["damage"].push_back({{"offset", d.offset},
                             {"event_index", d.event_index},
                             {"reason", d.reason},
                             {"resume_offset", d.resume_offset}});
    }
    j["channels"] = nlohmann::json::array();
    for (const ChannelStats& ch : channels) {
      nlohmann::json c = {
          {"channel", ch.channel},
          {"type", ch.type.empty() ? nlohmann::json(nullptr) : nlohmann::json(ch.type)},
          {"messages", ch.messages},
          {"bytes", ch.bytes},
          {"unknown_type_messages", ch.unknown},
          {"malformed_messages", ch.malformed},
          {"first_log_utime", ch.first_log},
          {"last_log_utime", ch.last_log},
          {"rate_hz", number_or_null(rate(ch.messages, ch.first_log, ch.last_log))},
          {"senders", nlohmann::json::array()}};
      if (ch.malformed > 0) {
        c["first_malformed"] = {{"event_index", ch.first_malformed_event},
                                {"offset", ch.first_malformed_offset},
                                {"problem", ch.first_malformed}};
      }
      for (const SenderStats& s : ch.senders) {
        c["senders"].push_back(
            {{"sender_id", s.sender_id},
             {"messages", s.messages},
             {"new", s.distinct},
             {"resent", s.resent},
             {"lost", s.lost()},
             {"out_of_order", s.out_of_order},
             {"first_seq", s.min_seq},
             {"last_seq", s.max_seq},
             {"first_utime", s.first_utime},
             {"last_utime", s.last_utime},
             {"utime_span_s", static_cast<double>(s.last_utime - s.first_utime) * 1e-6},
             {"rate_hz_utime", number_or_null(rate(s.distinct, s.first_utime, s.last_utime))}});
      }
      j["channels"].push_back(std::move(c));
    }
    out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  } else {
    fmt::print(out, "log {}: {} bytes, {} events, log time span {:.3f} s\n", o.log, r.bytes,
               r.events, static_cast<double>(last_log - first_log) * 1e-6);
    print_provenance(out, provenance, provenance_malformed, o.texts);
    fmt::print(out, "{:<32} {:<24} {:>10} {:>11} {:>8}\n", "channel", "type", "messages",
               "rate [Hz]", "senders");
    for (const ChannelStats& ch : channels) {
      fmt::print(out, "{:<32} {:<24} {:>10} {:>11.1f} {:>8}\n", ch.channel,
                 ch.type.empty() ? "(unknown type)" : ch.type, ch.messages,
                 rate(ch.messages, ch.first_log, ch.last_log), ch.senders.size());
      for (const SenderStats& s : ch.senders) {
        fmt::print(out,
                   "  sender {}: {} messages = {} new + {} re-sent; seq {}..{}, lost {}, out of "
                   "order {}; utime span {:.3f} s ({:.1f} Hz)\n",
                   s.sender_id, s.messages, s.distinct, s.resent, s.min_seq, s.max_seq, s.lost(),
                   s.out_of_order, static_cast<double>(s.last_utime - s.first_utime) * 1e-6,
                   rate(s.distinct, s.first_utime, s.last_utime));
      }
      if (ch.malformed > 0) {
        fmt::print(out,
                   "  {} malformed messages (not counted above), the first at event #{} (byte "
                   "offset {}): {}\n",
                   ch.malformed, ch.first_malformed_event, ch.first_malformed_offset,
                   ch.first_malformed);
      }
      if (ch.unknown > 0)
        fmt::print(out, "  {} messages of a type armlog does not know (no seq accounting)\n",
                   ch.unknown);
    }
  }
  return report_damage(r, o.skip_damaged, err);
}

}  // namespace arm::armlog
