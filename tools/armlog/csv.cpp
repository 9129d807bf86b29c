// armlog csv: chosen channels and fields as CSV, one row per message, in log order.
#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>

#include <charconv>
#include <map>
#include <optional>

#include "commands.hpp"
#include "common.hpp"

namespace arm::armlog {

namespace {

const std::vector<std::string> kPseudo = {"@event", "@log_utime", "@t", "@channel"};

struct Spec {
  std::string name;
  std::optional<std::size_t> index;  // name[index]
};

Spec parse_spec(const std::string& text) {
  Spec s;
  const std::size_t open = text.find('[');
  if (open == std::string::npos) {
    s.name = text;
  } else {
    std::size_t i = 0;
    const char* first = text.data() + open + 1;
    const char* last = text.data() + text.size() - 1;
    const auto [ptr, ec] = std::from_chars(first, last, i);
    if (text.back() != ']' || ec != std::errc() || ptr != last || open == 0) {
      throw InputError(
          fmt::format("--fields: '{}' is not a field name or name[index] (e.g. q or q[2])", text));
    }
    s.name = text.substr(0, open);
    s.index = i;
  }
  if (s.name.empty()) throw InputError("--fields: an empty field name (two commas in a row?)");
  return s;
}

std::string quoted(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

std::size_t length_of(const Value& v) {
  if (const auto* a = std::get_if<std::vector<double>>(&v)) return a->size();
  if (const auto* a = std::get_if<std::vector<std::int64_t>>(&v)) return a->size();
  if (const auto* a = std::get_if<std::vector<std::string>>(&v)) return a->size();
  return 0;
}

bool is_array(const Value& v) {
  return std::holds_alternative<std::vector<double>>(v) ||
         std::holds_alternative<std::vector<std::int64_t>>(v) ||
         std::holds_alternative<std::vector<std::string>>(v);
}

std::string element(const Value& v, std::size_t i) {
  if (const auto* a = std::get_if<std::vector<double>>(&v))
    return i < a->size() ? to_text((*a)[i]) : "";
  if (const auto* a = std::get_if<std::vector<std::int64_t>>(&v))
    return i < a->size() ? fmt::format("{}", (*a)[i]) : "";
  if (const auto* a = std::get_if<std::vector<std::string>>(&v))
    return i < a->size() ? quoted((*a)[i]) : "";
  return "";
}

struct Column {
  int pseudo = -1;  // index into kPseudo
  std::size_t field = 0;
  std::optional<std::size_t> index;
};

// How the columns map onto one type's fields.
struct TypePlan {
  std::unique_ptr<Accessor> accessor;
  std::vector<Column> columns;
};

std::string field_list(const Accessor& a) {
  std::string s;
  s = fmt::format("{}", fmt::join(a.field_names(), ", "));
  for (const auto& n : kPseudo) {
    s += ", ";
    s += n;
  }
  return s;
}

}  // namespace

int run_csv(const CsvOptions& o, std::ostream& out, std::ostream& err) {
  const ChannelFilter filter(o.channel);
  std::vector<std::string> header;  // column names, fixed by the first message
  std::map<std::string, TypePlan> plans;
  std::vector<std::string> seen_channels;
  std::int64_t rows = 0, malformed = 0;
  std::int64_t first_log = 0;
  bool any = false;

  auto make_plan = [&](const Event& e, const Classified& c) -> TypePlan& {
    const std::string type(c.type->name);
    auto it = plans.find(type);
    if (it != plans.end()) return it->second;
    TypePlan plan;
    plan.accessor = make_accessor(type);
    if (!plan.accessor) {
      throw InputError(fmt::format(
          "channel '{}' carries {}, whose fields csv does not read; it reads arm_state_t, "
          "arm_command_t, controller_status_t, lyapunov_report_t, refusal_t and sim_control_t",
          e.channel, type));
    }
    Accessor& a = *plan.accessor;
    if (!a.decode(e.data.data(), e.data.size()))
      throw InputError(fmt::format("event #{} on '{}' does not decode", e.index, e.channel));
    if (header.empty()) {
      // The first message fixes the columns; whole arrays expand to name[0], name[1], ...
      std::vector<std::string> specs = o.fields;
      if (specs.empty()) {
        specs.emplace_back("@log_utime");
        specs.insert(specs.end(), a.field_names().begin(), a.field_names().end());
      }
      for (const std::string& text : specs) {
        const Spec s = parse_spec(text);
        if (std::find(kPseudo.begin(), kPseudo.end(), s.name) != kPseudo.end() || s.index) {
          header.push_back(text);
          continue;
        }
        const auto f = a.find(s.name);
        if (!f) {
          throw InputError(fmt::format("unknown field '{}' for {} (channel '{}'); its fields: {}",
                                       s.name, type, e.channel, field_list(a)));
        }
        const Value v = a.get(*f);
        if (is_array(v)) {
          for (std::size_t i = 0; i < length_of(v); ++i)
            header.push_back(fmt::format("{}[{}]", s.name, i));
        } else {
          header.push_back(s.name);
        }
      }
      std::string line;
      for (const auto& h : header) {
        if (!line.empty()) line += ',';
        line += quoted(h);
      }
      out << line << "\n";
    }
    for (const std::string& h : header) {
      const Spec s = parse_spec(h);
      Column col;
      const auto p = std::find(kPseudo.begin(), kPseudo.end(), s.name);
      if (p != kPseudo.end()) {
        if (s.index) throw InputError(fmt::format("--fields: '{}' takes no index", s.name));
        col.pseudo = static_cast<int>(p - kPseudo.begin());
        plan.columns.push_back(col);
        continue;
      }
      const auto f = a.find(s.name);
      if (!f) {
        throw InputError(fmt::format("unknown field '{}' for {} (channel '{}'); its fields: {}",
                                     s.name, type, e.channel, field_list(a)));
      }
      if (s.index && !is_array(a.get(*f))) {
        throw InputError(fmt::format("field '{}' of {} is not an array; write it without [{}]",
                                     s.name, type, *s.index));
      }
      col.field = *f;
      col.index = s.index;
      plan.columns.push_back(col);
    }
    return plans.emplace(type, std::move(plan)).first->second;
  };

  const ScanResult r = scan_log(
      o.log, ScanOptions{o.skip_damaged, "csv", true},
      [&](const Event& e, const Classified& c) {
        if (!any) first_log = e.timestamp;
        any = true;
        if (std::find(seen_channels.begin(), seen_channels.end(), e.channel) == seen_channels.end())
          seen_channels.push_back(e.channel);
        if (!filter.matches(e.channel)) return true;
        if (!c.problem.empty()) {
          ++malformed;
          return true;
        }
        if (c.type == nullptr) {
          throw InputError(
              fmt::format("channel '{}' carries a type armlog does not know", e.channel));
        }
        TypePlan& plan = make_plan(e, c);
        Accessor& a = *plan.accessor;
        if (!a.decode(e.data.data(), e.data.size()))
          throw InputError(fmt::format("event #{} on '{}' does not decode", e.index, e.channel));
        std::string line;
        for (std::size_t k = 0; k < plan.columns.size(); ++k) {
          const Column& col = plan.columns[k];
          std::string cell;
          switch (col.pseudo) {
            case 0:
              cell = fmt::format("{}", e.number);
              break;
            case 1:
              cell = fmt::format("{}", e.timestamp);
              break;
            case 2:
              cell = to_text(static_cast<double>(e.timestamp - first_log) * 1e-6);
              break;
            case 3:
              cell = quoted(e.channel);
              break;
            default: {
              const Value v = a.get(col.field);
              if (col.index) {
                cell = element(v, *col.index);
              } else if (const auto* s = std::get_if<std::string>(&v)) {
                cell = quoted(*s);
              } else {
                cell = to_text(v);
              }
            }
          }
          if (k > 0) line += ',';
          line += cell;
        }
        out << line << "\n";
        ++rows;
        return true;
      },
      err);
  if (rows == 0 && r.damage.empty()) {
    std::string known;
    known = fmt::format("{}", fmt::join(seen_channels, ", "));
    throw InputError(
        fmt::format("no message on a channel matching --channel '{}' in '{}'; the "
                    "log has: {}",
                    o.channel, o.log, known.empty() ? "no events" : known));
  }
  if (malformed > 0) {
    fmt::print(err,
               "armlog csv: {} malformed messages on matching channels left out (armlog info "
               "says where)\n",
               malformed);
  }
  return report_damage(r, o.skip_damaged, err);
}

}  // namespace arm::armlog
