#include "fault_model.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

namespace arm::relay {
namespace {

std::string where(const std::string& origin, const std::string& text) {
  return origin + " ('" + text + "')";
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

double parse_number(const std::string& value, const std::string& key, const std::string& at) {
  double v = 0.0;
  const char* first = value.data();
  const char* last = value.data() + value.size();
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (value.empty() || ec != std::errc() || ptr != last) {
    throw RuleError(at + ": " + key + ": not a number: '" + value + "'");
  }
  return v;
}

std::uint64_t splitmix64(std::uint64_t& x) {
  x += 0x9e3779b97f4a7c15ULL;
  std::uint64_t z = x;
  z = (z ^ (z >> 30U)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27U)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31U);
}

/// [0, 1) from the top 53 bits: fully specified, unlike std::uniform_real_distribution.
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11U) * 0x1.0p-53; }

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

void validate_rule(const FaultRule& rule, const std::string& origin) {
  const std::string at = where(origin, rule.text);
  if (rule.pattern.empty()) throw RuleError(at + ": the channel regex is empty");
  try {
    const std::regex re(rule.pattern);
  } catch (const std::regex_error& e) {
    throw RuleError(at + ": channel regex '" + rule.pattern +
                    "' is not a valid regex: " + e.what());
  }
  const std::pair<const char*, double> probabilities[] = {{"loss", rule.loss},
                                                          {"datagram_loss", rule.datagram_loss},
                                                          {"duplicate", rule.duplicate},
                                                          {"reorder", rule.reorder}};
  for (const auto& [key, v] : probabilities) {
    if (!std::isfinite(v) || v < 0.0 || v > 1.0) {
      std::ostringstream os;
      os << at << ": " << key << ": a probability must be in [0, 1], got " << v;
      throw RuleError(os.str());
    }
  }
  const std::pair<const char*, double> times[] = {
      {"delay", rule.delay}, {"jitter", rule.jitter}, {"hold", rule.hold}};
  for (const auto& [key, v] : times) {
    if (!std::isfinite(v) || v < 0.0 || v > kMaxRuleSeconds) {
      std::ostringstream os;
      os << at << ": " << key << ": a time [s] must be in [0, " << kMaxRuleSeconds << "], got "
         << v;
      throw RuleError(os.str());
    }
  }
  if (rule.reorder > 0.0 && rule.hold <= 0.0) {
    throw RuleError(at + ": hold: must be > 0 when reorder > 0 (a held-back copy needs a delay)");
  }
}

FaultRule parse_rule(const std::string& text, const std::string& origin) {
  FaultRule rule;
  rule.text = text;
  const std::string at = where(origin, text);
  const auto colon = text.rfind(':');
  if (colon == std::string::npos) {
    throw RuleError(at + ": expected REGEX:key=value,... (no ':' found)");
  }
  rule.pattern = text.substr(0, colon);
  const std::string fields = text.substr(colon + 1);
  std::set<std::string> seen;
  std::size_t pos = 0;
  while (pos <= fields.size() && !fields.empty()) {
    const auto comma = fields.find(',', pos);
    const std::string item =
        trim(fields.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
    pos = comma == std::string::npos ? fields.size() + 1 : comma + 1;
    if (item.empty()) throw RuleError(at + ": an empty field (two commas, or a trailing one)");
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw RuleError(fmt::format("{}: {}: expected key=value", at, item));
    const std::string key = trim(item.substr(0, eq));
    const std::string value = trim(item.substr(eq + 1));
    if (!seen.insert(key).second) throw RuleError(fmt::format("{}: {}: given twice", at, key));
    double* target = nullptr;
    if (key == "loss") {
      target = &rule.loss;
    } else if (key == "datagram_loss") {
      target = &rule.datagram_loss;
    } else if (key == "delay") {
      target = &rule.delay;
    } else if (key == "jitter") {
      target = &rule.jitter;
    } else if (key == "duplicate") {
      target = &rule.duplicate;
    } else if (key == "reorder") {
      target = &rule.reorder;
    } else if (key == "hold") {
      target = &rule.hold;
    } else {
      throw RuleError(fmt::format(
          "{}: {}: unknown field (known: loss, datagram_loss, delay, jitter, duplicate, reorder, "
          "hold)",
          at, key));
    }
    *target = parse_number(value, key, at);
  }
  validate_rule(rule, origin);
  return rule;
}

std::vector<FaultRule> read_rules_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw RuleError(path + ": cannot be read");
  std::vector<FaultRule> rules;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    rules.push_back(parse_rule(t, path + ":" + std::to_string(number)));
  }
  return rules;
}

FaultModel::FaultModel(std::vector<FaultRule> rules, std::uint64_t seed)
    : rules_(std::move(rules)), seed_(seed) {
  regexes_.reserve(rules_.size());
  for (std::size_t i = 0; i < rules_.size(); ++i) {
    validate_rule(rules_[i], "rule " + std::to_string(i + 1));
    regexes_.emplace_back(rules_[i].pattern);
  }
}

int FaultModel::rule_for(const std::string& channel) const {
  for (std::size_t i = 0; i < regexes_.size(); ++i) {
    if (std::regex_match(channel, regexes_[i])) return static_cast<int>(i);
  }
  return -1;
}

FaultModel::ChannelState& FaultModel::state_for(const std::string& channel, int stream) {
  const std::string key = std::to_string(stream) + '\n' + channel;
  auto it = channels_.find(key);
  if (it == channels_.end()) {
    it = channels_.try_emplace(key).first;
    ChannelState& s = it->second;
    s.rule = rule_for(channel);
    std::uint64_t x = seed_ ^ fnv1a64(channel.data(), channel.size());
    x ^= static_cast<std::uint64_t>(stream) * 0xd1b54a32d192ed03ULL;
    const std::uint64_t a = splitmix64(x);
    const std::uint64_t b = splitmix64(x);
    std::seed_seq seq{static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(a >> 32U),
                      static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(b >> 32U)};
    s.rng.seed(seq);
  }
  return it->second;
}

std::size_t lcm_datagrams(const std::string& channel, std::size_t payload_size) {
  const std::size_t framed = channel.size() + 1 + payload_size;
  if (framed <= kLcmShortMessageMaxSize) return 1;
  return (framed + kLcmFragmentMaxPayload - 1) / kLcmFragmentMaxPayload;
}

double drop_probability(const FaultRule& rule, std::size_t datagrams) {
  // (1 - P)^F as exp(F log1p(-P)): exact enough for small P and large F; P = 1 gives 0.
  const double datagram_survival =
      std::exp(static_cast<double>(datagrams) * std::log1p(-rule.datagram_loss));
  return 1.0 - (1.0 - rule.loss) * datagram_survival;
}

Decision FaultModel::decide(const std::string& channel, double arrival, int stream,
                            std::size_t payload_size) {
  ChannelState& s = state_for(channel, stream);
  Decision d;
  d.rule = s.rule;
  d.datagrams = lcm_datagrams(channel, payload_size);
  if (s.rule < 0) {
    d.releases.push_back({arrival, false, false});
    return d;
  }
  const FaultRule& r = rules_[static_cast<std::size_t>(s.rule)];
  // Always six draws per message, so message k's decision does not depend on earlier outcomes.
  const double u_loss = unit(s.rng);
  const double u_dup = unit(s.rng);
  const double u_jitter[2] = {unit(s.rng), unit(s.rng)};
  const double u_hold[2] = {unit(s.rng), unit(s.rng)};
  if (u_loss < r.loss) return d;
  if (r.datagram_loss > 0.0 && u_loss < drop_probability(r, d.datagrams)) {
    d.datagram_dropped = true;
    return d;
  }
  const int copies = u_dup < r.duplicate ? 2 : 1;
  for (int c = 0; c < copies; ++c) {
    const bool held = u_hold[c] < r.reorder;
    const double t = arrival + r.delay + r.jitter * u_jitter[c] + (held ? r.hold : 0.0);
    d.releases.push_back({t, c == 1, held});
  }
  return d;
}

}  // namespace arm::relay
