// The fault model of arm-relay: per-channel rules (loss, delay, jitter, duplication, reordering)
// and a seeded decision, for each message, of the times at which it is released. No LCM inside:
// the relay node feeds it (channel, arrival time) and publishes at the times it returns.
#pragma once

#include <cstdint>
#include <random>
#include <regex>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace arm::relay {

/// A refused rule; what() names the rule (its number and text) and the field.
class RuleError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// One rule. Text form (--rule, and one per line in a --rules file):
///   REGEX:key=value,key=value,...
/// split at the LAST ':' (values never contain one, so a regex may). REGEX is ECMAScript,
/// matched against the whole channel name (as LCM's subscribe does). Keys, all optional:
struct FaultRule {
  std::string text;        ///< the rule as given (for messages)
  std::string pattern;     ///< the channel regex
  double loss = 0.0;       ///< [1] probability that a message is dropped
  double delay = 0.0;      ///< [s] fixed delay added to every copy
  double jitter = 0.0;     ///< [s] each copy gets a further delay uniform in [0, jitter)
  double duplicate = 0.0;  ///< [1] probability that a message is released twice
  double reorder = 0.0;    ///< [1] probability that a copy is held back by `hold` more
  double hold = 0.01;      ///< [s] the extra delay of a held-back copy, so later ones overtake
};

/// The largest delay, jitter or hold a rule may ask for [s].
inline constexpr double kMaxRuleSeconds = 3600.0;

/// Parses and validates one rule; `origin` names it in errors (e.g. "--rule 2" or "file:3").
/// Throws RuleError naming origin, text and field.
FaultRule parse_rule(const std::string& text, const std::string& origin);

/// Checks the ranges (probabilities in [0, 1], times finite in [0, kMaxRuleSeconds]) and the regex.
void validate_rule(const FaultRule& rule, const std::string& origin);

/// A rules file: one rule per line in the text form; blank lines and lines starting with '#'
/// are skipped. Errors name the file and line. Throws RuleError (also when it cannot be read).
std::vector<FaultRule> read_rules_file(const std::string& path);

/// One release of a message.
struct Release {
  double time = 0.0;       ///< [s] on the caller's clock (arrival + delays)
  bool duplicate = false;  ///< the second copy
  bool held_back = false;  ///< delayed by the reorder rule's hold
};

/// The decision of one message: empty = dropped; one release; two = duplicated.
struct Decision {
  std::vector<Release> releases;
  int rule = -1;  ///< index of the rule that applied, -1 = none (released at arrival)
};

/// Seeded decisions. Random numbers come from one std::mt19937_64 per (stream, channel),
/// seeded from (seed, stream, FNV-1a of the channel name) through SplitMix64, and every message
/// on a rule consumes exactly six draws. So the decisions for the k-th message of a channel
/// depend only on the seed, the stream, the channel name and k: not on other channels' traffic
/// (whose interleaving with this channel's changes from run to run on a real bus) nor on
/// arrival times (which only shift release times). `stream` separates directions (A->B = 0,
/// B->A = 1). Rules are tried in order; the first whose regex matches the whole name wins.
class FaultModel {
 public:
  FaultModel(std::vector<FaultRule> rules, std::uint64_t seed);

  [[nodiscard]] Decision decide(const std::string& channel, double arrival, int stream = 0);

  /// The index of the rule that applies to a channel, -1 for none.
  [[nodiscard]] int rule_for(const std::string& channel) const;
  [[nodiscard]] const std::vector<FaultRule>& rules() const { return rules_; }
  [[nodiscard]] std::uint64_t seed() const { return seed_; }

 private:
  struct ChannelState {
    int rule = -1;
    std::mt19937_64 rng;
  };
  ChannelState& state_for(const std::string& channel, int stream);

  std::vector<FaultRule> rules_;
  std::vector<std::regex> regexes_;
  std::uint64_t seed_;
  std::unordered_map<std::string, ChannelState> channels_;  // key: stream '\n' channel
};

/// FNV-1a, 64 bit (stable across builds, unlike std::hash).
std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t h = 0xcbf29ce484222325ULL);

}  // namespace arm::relay
