// armlog csv: chosen channels and fields as CSV, one row per message, in log order. Columns come
// from the messages/*.lcm definitions (lcm_schema.hpp), so every type is covered and a field
// renamed there is a column of the new name without an edit here.
#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <unordered_map>

#include "arm/messages/decode.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "big_endian.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace arm::armlog {

namespace {

const std::vector<std::string> kPseudo = {"@event", "@log_utime", "@t", "@channel", "@sim_t"};

struct Spec {
  std::string text;  // as given: "q", "q[2]", "knots[0].q", "@t"
  std::string base;  // the top-level field (or pseudo column): "q", "knots", "@t"
  bool indexed = false;
};

Spec parse_spec(const std::string& text) {
  if (text.empty()) throw InputError("--fields: an empty field name (two commas in a row?)");
  static const std::regex path(
      R"(^(@?[A-Za-z_][A-Za-z0-9_]*)((\[[0-9]+\])*)((\.[A-Za-z_][A-Za-z0-9_]*(\[[0-9]+\])*)*)$)");
  std::smatch m;
  if (!std::regex_match(text, m, path)) {
    throw InputError(fmt::format(
        "--fields: '{}' is not a field name or name[index] (e.g. q, q[2] or knots[0].q)", text));
  }
  Spec s{text, m[1].str(), m[2].length() > 0};
  if (s.base[0] == '@') {
    if (std::find(kPseudo.begin(), kPseudo.end(), s.base) == kPseudo.end()) {
      throw InputError(
          fmt::format("--fields: '{}' is not one of {}", s.base, fmt::join(kPseudo, ", ")));
    }
    if (text != s.base) throw InputError(fmt::format("--fields: '{}' takes no index", s.base));
  }
  return s;
}

std::string csv_quoted(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

std::string field_list(const LcmStruct& t) {
  std::vector<std::string> names;
  for (const LcmField& f : t.fields) names.push_back(f.name);
  names.insert(names.end(), kPseudo.begin(), kPseudo.end());
  return fmt::format("{}", fmt::join(names, ", "));
}

bool selects(const std::string& spec, const std::string& path) {
  if (path.size() < spec.size() || path.compare(0, spec.size(), spec) != 0) return false;
  return path.size() == spec.size() || path[spec.size()] == '[' || path[spec.size()] == '.';
}

/// One CSV output (standard output, -o FILE, or a channel's file in --output-dir).
struct Sink {
  std::ostream* out = nullptr;
  std::unique_ptr<std::ofstream> file;
  std::string path;  // the file, for --output-dir
  std::string type;  // the type that fixed the columns
  std::vector<std::string> columns;
  std::int64_t rows = 0;
};

/// A nested path ("knots[0].q[1]") must name fields of the definitions all the way down, with
/// no more indexes than each has dimensions and every struct array indexed before a '.'.
void check_path(const LcmStruct& top, const std::string& text) {
  static const std::regex segment(R"(([A-Za-z_][A-Za-z0-9_]*)((\[[0-9]+\])*))");
  const LcmStruct* s = &top;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = text.find('.', start);
    const std::string part = text.substr(start, dot == std::string::npos ? dot : dot - start);
    std::smatch m;
    std::regex_match(part, m, segment);
    const std::string name = m[1].str();
    const auto f = std::find_if(s->fields.begin(), s->fields.end(),
                                [&](const LcmField& x) { return x.name == name; });
    if (f == s->fields.end()) {
      throw InputError(fmt::format("--fields: '{}': {} has no field '{}'", text, s->name, name));
    }
    const auto indexes = static_cast<std::size_t>(std::count(part.begin(), part.end(), '['));
    if (indexes > f->dims.size()) {
      throw InputError(
          fmt::format("--fields: '{}': {} has {} dimension(s)", text, name, f->dims.size()));
    }
    if (dot == std::string::npos) return;
    if (f->nested == nullptr) {
      throw InputError(fmt::format("--fields: '{}': {} is not a struct", text, name));
    }
    if (indexes < f->dims.size()) {
      throw InputError(
          fmt::format("--fields: '{}': {} is an array; index it before the '.' ({}[0].{})", text,
                      name, name, text.substr(dot + 1)));
    }
    s = f->nested;
    start = dot + 1;
  }
}

/// The columns a sink gets from its first message.
std::vector<std::string> columns_for(const CsvOptions& o, const Event& e, const LcmStruct& t,
                                     const std::vector<FlatCell>& cells) {
  std::vector<std::string> specs = o.fields;
  if (specs.empty()) {
    specs = {"@log_utime", "@sim_t"};
    for (const LcmField& f : t.fields) specs.push_back(f.name);
  }
  std::vector<std::string> columns;
  for (const std::string& text : specs) {
    const Spec s = parse_spec(text);
    if (s.base[0] == '@') {
      columns.push_back(text);
      continue;
    }
    const auto f = std::find_if(t.fields.begin(), t.fields.end(),
                                [&](const LcmField& x) { return x.name == s.base; });
    if (f == t.fields.end()) {
      throw InputError(fmt::format("unknown field '{}' for {} (channel '{}'); its fields: {}",
                                   s.base, t.name, e.channel, field_list(t)));
    }
    if (s.indexed && f->dims.empty()) {
      throw InputError(
          fmt::format("field '{}' of {} is not an array; write it without [...]", s.base, t.name));
    }
    check_path(t, text);
    bool any = false;
    for (const FlatCell& c : cells) {
      if (selects(text, c.path)) {
        columns.push_back(c.path);
        any = true;
      }
    }
    // An element the first message does not have stays a column (empty where absent).
    if (!any && s.indexed) columns.push_back(text);
  }
  return columns;
}

/// "panda/ARM_STATE" -> "panda.ARM_STATE.csv": bytes other than letters, digits, '_', '-' and
/// '.' become '_' ('/' becomes '.'), so no name leaves the directory.
std::string file_name(const std::string& channel) {
  std::string s;
  for (char c : channel) {
    if (c == '/') {
      s += '.';
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') {
      s += c;
    } else {
      s += '_';
    }
  }
  if (s.empty() || s[0] == '.') s = "_" + s;
  return s + ".csv";
}

/// The channels matching the filter and the type of each one's first message (by fingerprint;
/// "" if armlog does not know it): read before writing, so that a mix of types for one output
/// is refused before any row is written.
std::vector<std::pair<std::string, std::string>> matching_channels(const CsvOptions& o,
                                                                   const ChannelFilter& filter) {
  std::vector<std::pair<std::string, std::string>> out;
  LogReader log(o.log, o.skip_damaged);
  Event e;
  while (log.next(e)) {
    if (!filter.matches(e.channel)) continue;
    if (std::any_of(out.begin(), out.end(), [&](const auto& p) { return p.first == e.channel; }))
      continue;
    const TypeInfo* t = e.data.size() >= 8
                            ? type_by_fingerprint(static_cast<std::int64_t>(be64(e.data.data())))
                            : nullptr;
    out.emplace_back(e.channel, t ? std::string(t->name) : std::string());
  }
  return out;
}

/// Sim time per arm prefix: the newest state's sim_utime and, for messages that name the state
/// they answer (state_seq), that state's.
class SimClock {
 public:
  void on_state(const std::string& prefix, std::int64_t seq, std::int64_t sim_utime) {
    Arm& a = arms_[prefix];
    a.newest = sim_utime;
    a.by_seq[seq] = sim_utime;
    a.order.push_back(seq);
    if (a.order.size() > kKeep) {
      const auto old = a.order.front();
      a.order.erase(a.order.begin());
      if (std::find(a.order.begin(), a.order.end(), old) == a.order.end()) a.by_seq.erase(old);
    }
  }
  [[nodiscard]] std::optional<std::int64_t> at(const std::string& prefix,
                                               std::optional<std::int64_t> state_seq) const {
    const auto it = arms_.find(prefix);
    if (it == arms_.end()) return std::nullopt;
    if (state_seq) {
      const auto s = it->second.by_seq.find(*state_seq);
      if (s != it->second.by_seq.end()) return s->second;
    }
    return it->second.newest;
  }

 private:
  static constexpr std::size_t kKeep = 256;  // states remembered per arm for state_seq
  struct Arm {
    std::optional<std::int64_t> newest;
    std::unordered_map<std::int64_t, std::int64_t> by_seq;
    std::vector<std::int64_t> order;
  };
  std::map<std::string, Arm> arms_;
};

std::string prefix_of(const std::string& channel) {
  const std::size_t slash = channel.rfind('/');
  return slash == std::string::npos ? "" : channel.substr(0, slash);
}

}  // namespace

int run_csv(const CsvOptions& o, std::ostream& out, std::ostream& err) {
  const ChannelFilter filter(o.channel);
  const bool per_channel = !o.output_dir.empty();
  for (const std::string& f : o.fields) (void)parse_spec(f);

  if (!per_channel) {
    const auto channels = matching_channels(o, filter);
    std::vector<std::string> types, listed;
    for (const auto& [channel, type] : channels) {
      listed.push_back(fmt::format("{} ({})", channel, type.empty() ? "unknown type" : type));
      if (!type.empty() && std::find(types.begin(), types.end(), type) == types.end())
        types.push_back(type);
    }
    if (types.size() > 1) {
      throw InputError(fmt::format(
          "--channel '{}' matches channels of {} types ({}); one CSV holds one type: give "
          "--output-dir DIR for one file per channel, or a narrower --channel",
          o.channel, types.size(), fmt::join(listed, ", ")));
    }
  } else {
    std::error_code ec;
    std::filesystem::create_directories(o.output_dir, ec);
    if (ec || !std::filesystem::is_directory(o.output_dir)) {
      throw InputError(
          fmt::format("--output-dir '{}' is not a directory I can create or use", o.output_dir));
    }
  }

  Sink single;
  single.out = &out;
  std::map<std::string, Sink> sinks;  // per channel, --output-dir
  std::map<std::string, std::string> file_owner;
  std::vector<std::string> seen_channels;
  std::map<std::string, std::int64_t> unknown;  // channel -> messages of a type armlog lacks
  std::int64_t rows = 0, malformed = 0;
  std::int64_t first_log = 0;
  bool any = false;
  SimClock sim;

  auto sink_for = [&](const std::string& channel) -> Sink& {
    if (!per_channel) return single;
    auto it = sinks.find(channel);
    if (it != sinks.end()) return it->second;
    Sink s;
    const std::string name = file_name(channel);
    if (auto owner = file_owner.find(name); owner != file_owner.end()) {
      throw InputError(fmt::format("channels '{}' and '{}' would both be written to '{}'",
                                   owner->second, channel, name));
    }
    file_owner[name] = channel;
    s.path = (std::filesystem::path(o.output_dir) / name).string();
    s.file = std::make_unique<std::ofstream>(s.path);
    if (!*s.file) throw InputError(fmt::format("cannot write '{}'", s.path));
    s.out = s.file.get();
    return sinks.emplace(channel, std::move(s)).first->second;
  };

  const ScanResult r = scan_log(
      o.log, ScanOptions{o.skip_damaged, "csv", true},
      [&](const Event& e, const Classified& c) {
        if (!any) first_log = e.timestamp;
        any = true;
        if (std::find(seen_channels.begin(), seen_channels.end(), e.channel) == seen_channels.end())
          seen_channels.push_back(e.channel);
        const std::string prefix = prefix_of(e.channel);
        std::optional<std::int64_t> own_sim;
        if (c.problem.empty() && c.type != nullptr && c.type->name == "arm_state_t") {
          if (const auto s = messages::decode<arm_msgs::arm_state_t>(
                  e.data.data(), static_cast<int>(e.data.size()))) {
            sim.on_state(prefix, s->seq, s->sim_utime);
            own_sim = s->sim_utime;
          }
        }
        if (!filter.matches(e.channel)) return true;
        if (!c.problem.empty()) {
          ++malformed;
          return true;
        }
        if (c.type == nullptr) {
          ++unknown[e.channel];
          return true;
        }
        const LcmStruct* type = lcm_struct(c.type->name);
        if (type == nullptr) {
          throw std::logic_error(fmt::format("{} has no messages/*.lcm definition", c.type->name));
        }
        const Json msg = decode_classified(*type, e);
        const std::vector<FlatCell> cells = flatten(*type, msg);
        Sink& sink = sink_for(e.channel);
        if (sink.type.empty()) {
          sink.type = type->name;
          sink.columns = columns_for(o, e, *type, cells);
          std::string line;
          for (std::size_t k = 0; k < sink.columns.size(); ++k) {
            if (k > 0) line += ',';
            line += csv_quoted(sink.columns[k]);
          }
          *sink.out << line << "\n";
        }
        std::unordered_map<std::string_view, const std::string*> by_path;
        by_path.reserve(cells.size());
        for (const FlatCell& cell : cells) by_path.emplace(cell.path, &cell.text);
        std::optional<std::int64_t> sim_utime = own_sim;
        if (!sim_utime) {
          std::optional<std::int64_t> state_seq;
          if (const auto f = msg.find("state_seq"); f != msg.end() && f->is_number_integer())
            state_seq = f->get<std::int64_t>();
          sim_utime = sim.at(prefix, state_seq);
        }
        std::string line;
        for (std::size_t k = 0; k < sink.columns.size(); ++k) {
          const std::string& col = sink.columns[k];
          if (k > 0) line += ',';
          if (col == "@event") {
            line += fmt::format("{}", e.number);
          } else if (col == "@log_utime") {
            line += fmt::format("{}", e.timestamp);
          } else if (col == "@t") {
            line += to_text(static_cast<double>(e.timestamp - first_log) / 1e6);
          } else if (col == "@channel") {
            line += csv_quoted(e.channel);
          } else if (col == "@sim_t") {
            if (sim_utime) line += to_text(static_cast<double>(*sim_utime) / 1e6);
          } else if (const auto it = by_path.find(col); it != by_path.end()) {
            line += csv_quoted(*it->second);
          }
        }
        *sink.out << line << "\n";
        ++sink.rows;
        ++rows;
        return true;
      },
      err);
  if (rows == 0 && r.damage.empty()) {
    std::string known;
    known = fmt::format("{}", fmt::join(seen_channels, ", "));
    if (!unknown.empty()) {
      throw InputError(
          fmt::format("channel '{}' carries a type armlog does not know", unknown.begin()->first));
    }
    throw InputError(
        fmt::format("no message on a channel matching --channel '{}' in '{}'; the "
                    "log has: {}",
                    o.channel, o.log, known.empty() ? "no events" : known));
  }
  for (const auto& [channel, n] : unknown) {
    fmt::print(err, "armlog csv: {} messages on '{}' left out: a type armlog does not know\n", n,
               channel);
  }
  if (malformed > 0) {
    fmt::print(err,
               "armlog csv: {} malformed messages on matching channels left out (armlog info "
               "says where)\n",
               malformed);
  }
  for (auto& [channel, sink] : sinks) {
    sink.file->flush();
    if (!*sink.file) throw InputError(fmt::format("writing '{}' failed", sink.path));
    fmt::print(out, "{}\t{} rows\t{}\n", sink.path, sink.rows, channel);
  }
  return report_damage(r, o.skip_damaged, err);
}

}  // namespace arm::armlog
