// The fault model of arm-relay: per-channel rules (loss, delay, jitter, duplication, reordering)
// and a reproducible random decision, for each message, of the times at which it is released. No
// LCM inside: the relay node feeds it (channel, arrival time) and publishes at the times it
// returns.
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
  std::string text;     ///< the rule as given (for messages)
  std::string pattern;  ///< the channel regex
  double loss = 0.0;    ///< [1] probability that a message is dropped
  /// [1] probability that one UDP datagram of the message is lost. LCM's udpm sends a message
  /// as lcm_datagrams(channel, size) datagrams (fragments) and drops the whole message when one
  /// of them is missing, so the message is lost with probability 1 - (1 - P)^F; independent of
  /// `loss` (both apply: the message survives with probability (1 - loss) (1 - P)^F).
  double datagram_loss = 0.0;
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

/// LCM 1.3.1's udpm framing on Linux (lcm/udpm_util.h): a message whose channel name, its NUL
/// and payload fit in kLcmShortMessageMaxSize bytes goes in one datagram; a larger one is split
/// into fragments of kLcmFragmentMaxPayload bytes of (channel, NUL, payload), each one datagram
/// (at most 65535 of them; LCM_MAX_MESSAGE_SIZE = 2^28 bytes is the receiver's limit).
inline constexpr std::size_t kLcmShortMessageMaxSize =
    65499;  ///< [bytes] LCM_SHORT_MESSAGE_MAX_SIZE
inline constexpr std::size_t kLcmFragmentMaxPayload = 65487;  ///< [bytes] LCM_FRAGMENT_MAX_PAYLOAD

/// The number of UDP datagrams LCM's udpm publish sends for a message of `payload_size` bytes on
/// `channel` (lcm_udpm_publish: 1, or ceil((strlen(channel) + 1 + size) / 65487)).
std::size_t lcm_datagrams(const std::string& channel, std::size_t payload_size);

/// [1] the probability that a message of `datagrams` datagrams is dropped by a rule:
/// 1 - (1 - loss) (1 - datagram_loss)^datagrams.
double drop_probability(const FaultRule& rule, std::size_t datagrams);

/// One release of a message.
struct Release {
  double time = 0.0;       ///< [s] on the caller's clock (arrival + delays)
  bool duplicate = false;  ///< the second copy
  bool held_back = false;  ///< delayed by the reorder rule's hold
};

/// The decision of one message: empty = dropped; one release; two = duplicated.
struct Decision {
  std::vector<Release> releases;
  int rule = -1;              ///< index of the rule that applied, -1 = none (released at arrival)
  std::size_t datagrams = 1;  ///< lcm_datagrams() of the message
  bool datagram_dropped = false;  ///< dropped by datagram_loss (not by loss)
};

/// Reproducible random decisions. Random numbers come from one std::mt19937_64 per (stream,
/// channel), reproducible random from (seed, stream, FNV-1a of the channel name) through
/// SplitMix64, and every message on a rule consumes exactly six draws (one decides the drop, by
/// loss and datagram_loss together: u < loss is a message loss, loss <= u < drop_probability() a
/// datagram loss). So the decisions for the k-th message of a channel depend only on the RNG seed,
/// the stream, the channel name and k: not on other channels' traffic (whose interleaving with this
/// channel's changes from run to run on a real bus) nor on arrival times (which only shift release
/// times). `stream` separates directions (A->B = 0, B->A = 1). Rules are tried in order; the first
/// whose regex matches the whole name wins.
class FaultModel {
 public:
  FaultModel(std::vector<FaultRule> rules, std::uint64_t seed);

  /// `payload_size` [bytes]: the message's size, for datagram_loss (0: a one-datagram message).
  [[nodiscard]] Decision decide(const std::string& channel, double arrival, int stream = 0,
                                std::size_t payload_size = 0);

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
