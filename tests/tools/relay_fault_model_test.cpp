// The fault model of arm-relay (tools/arm_relay/fault_model.hpp), without LCM: rates, times,
// ordering, determinism and refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "fault_model.hpp"

namespace {

using arm::relay::Decision;
using arm::relay::FaultModel;
using arm::relay::FaultRule;
using arm::relay::lcm_datagrams;
using arm::relay::parse_rule;
using arm::relay::RuleError;

constexpr int kN = 10000;
constexpr double kPeriod = 0.001;  // [s] arrivals at 1 kHz, as the plant's state stream

FaultModel model_of(const std::string& rule, std::uint64_t seed = 7) {
  return FaultModel({parse_rule(rule, "test")}, seed);
}

/// A binomial count's 5-sigma half width: a correct model fails this about once in 1.7 million
/// runs, while a rate off by a few percent of itself over 10000 draws fails it.
double five_sigma(double p, int n) { return 5.0 * std::sqrt(n * p * (1.0 - p)); }

TEST(RelayFaultModel, LossRateWithinFiveSigmaOfTheSetProbability) {
  for (const double p : {0.01, 0.1, 0.2, 0.5}) {
    FaultModel m = model_of("X:loss=" + std::to_string(p));
    int dropped = 0;
    for (int i = 0; i < kN; ++i) dropped += m.decide("X", i * kPeriod).releases.empty() ? 1 : 0;
    EXPECT_NEAR(dropped, p * kN, five_sigma(p, kN)) << "loss " << p;
  }
}

TEST(RelayFaultModel, ZeroLossForwardsEverythingInOrderAtArrival) {
  FaultModel ruled = model_of("X:loss=0");
  FaultModel none({}, 7);  // no rule: passes untouched
  for (FaultModel* m : {&ruled, &none}) {
    double last = -1.0;
    for (int i = 0; i < kN; ++i) {
      const Decision d = m->decide("X", i * kPeriod);
      ASSERT_EQ(d.releases.size(), 1U) << "message " << i;
      EXPECT_EQ(d.releases[0].time, i * kPeriod);  // exact: nothing added
      EXPECT_GT(d.releases[0].time, last);
      last = d.releases[0].time;
    }
  }
  EXPECT_EQ(none.decide("X", 0.0).rule, -1);
  EXPECT_EQ(ruled.decide("X", 0.0).rule, 0);
}

TEST(RelayFaultModel, DelayPlusJitterReleaseTimesWithinTheInterval) {
  const double delay = 0.005, jitter = 0.002;
  FaultModel m = model_of("X:delay=0.005,jitter=0.002");
  double lo = HUGE_VAL, hi = -HUGE_VAL, sum = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double t = i * kPeriod;
    const Decision d = m.decide("X", t);
    ASSERT_EQ(d.releases.size(), 1U);
    const double extra = d.releases[0].time - t;
    // 1e-12 s: the rounding of t + delay + jitter * u at t <= 10 s.
    EXPECT_GE(extra, delay - 1e-12);
    EXPECT_LE(extra, delay + jitter + 1e-12);
    lo = std::min(lo, extra);
    hi = std::max(hi, extra);
    sum += extra;
  }
  // Uniform jitter fills the interval: over 10000 draws the extremes come within 0.1 % of
  // jitter of its ends (each misses with probability 0.999^10000 = 5e-5), and the mean is the
  // middle within 5 sigma (sigma = jitter / sqrt(12 N)).
  EXPECT_LT(lo - delay, 0.001 * jitter);
  EXPECT_GT(hi - delay, 0.999 * jitter);
  EXPECT_NEAR(sum / kN, delay + jitter / 2, 5.0 * jitter / std::sqrt(12.0 * kN));
}

TEST(RelayFaultModel, DuplicationRateWithinFiveSigma) {
  const double p = 0.05;
  FaultModel m = model_of("X:duplicate=0.05,delay=0.001");
  int twice = 0;
  for (int i = 0; i < kN; ++i) {
    const Decision d = m.decide("X", i * kPeriod);
    ASSERT_GE(d.releases.size(), 1U);
    ASSERT_LE(d.releases.size(), 2U);
    if (d.releases.size() == 2) {
      ++twice;
      EXPECT_FALSE(d.releases[0].duplicate);
      EXPECT_TRUE(d.releases[1].duplicate);
    }
  }
  EXPECT_NEAR(twice, p * kN, five_sigma(p, kN));
}

TEST(RelayFaultModel, ReorderProducesOvertakesAndNeverLosesAMessage) {
  // hold 5 ms at 1 kHz: a held message is overtaken by about five later ones.
  const double p = 0.05;
  FaultModel m = model_of("X:reorder=0.05,hold=0.005");
  std::vector<std::pair<double, int>> releases;  // (time, arrival number)
  int held = 0;
  for (int i = 0; i < kN; ++i) {
    const Decision d = m.decide("X", i * kPeriod);
    ASSERT_EQ(d.releases.size(), 1U) << "reorder must never drop (message " << i << ")";
    held += d.releases[0].held_back ? 1 : 0;
    releases.emplace_back(d.releases[0].time, i);
  }
  EXPECT_NEAR(held, p * kN, five_sigma(p, kN));
  std::stable_sort(releases.begin(), releases.end());
  int overtaken = 0, max_seen = -1;
  std::vector<bool> present(kN, false);
  for (const auto& [t, i] : releases) {
    if (i < max_seen) ++overtaken;
    max_seen = std::max(max_seen, i);
    present[static_cast<std::size_t>(i)] = true;
  }
  EXPECT_EQ(std::count(present.begin(), present.end(), true), kN);
  // Every held message is overtaken, except where the next message was held as well and then
  // released after it; so at least half of the held ones (p^2 of pairs are both held).
  EXPECT_GT(overtaken, held / 2);
  EXPECT_LE(overtaken, held);
}

TEST(RelayFaultModel, SameSeedSameDecisionsDifferentSeedDifferent) {
  const std::string rule = "X.*:loss=0.2,delay=0.002,jitter=0.003,duplicate=0.1,reorder=0.1";
  auto run = [&](std::uint64_t seed, bool interleave) {
    FaultModel m = model_of(rule, seed);
    std::vector<double> out;
    for (int i = 0; i < 2000; ++i) {
      // Another channel's traffic in between must not change this channel's decisions.
      if (interleave) (void)m.decide("XOTHER", i * kPeriod);
      for (const auto& r : m.decide("X1", i * kPeriod).releases) out.push_back(r.time);
      out.push_back(-1.0);  // message boundary
    }
    return out;
  };
  EXPECT_EQ(run(42, false), run(42, false));
  EXPECT_EQ(run(42, false), run(42, true));
  EXPECT_NE(run(42, false), run(43, false));
  // And the direction (stream) is a separate sequence.
  FaultModel a = model_of(rule, 42), b = model_of(rule, 42);
  std::vector<std::size_t> sa, sb;
  for (int i = 0; i < 200; ++i) {
    sa.push_back(a.decide("X1", 0.0, 0).releases.size());
    sb.push_back(b.decide("X1", 0.0, 1).releases.size());
  }
  EXPECT_NE(sa, sb);
}

TEST(RelayFaultModel, FirstMatchingRuleWinsOverTheWholeName) {
  FaultModel m({parse_rule("ARM_STATE:loss=1", "r1"), parse_rule("ARM_.*:delay=0.5", "r2")}, 1);
  EXPECT_EQ(m.rule_for("ARM_STATE"), 0);
  EXPECT_EQ(m.rule_for("ARM_COMMAND"), 1);
  EXPECT_EQ(m.rule_for("X_ARM_STATE"), -1);  // anchored, as LCM's subscribe
  EXPECT_TRUE(m.decide("ARM_STATE", 0.0).releases.empty());
  EXPECT_EQ(m.decide("ARM_COMMAND", 1.0).releases.at(0).time, 1.5);
  // The regex may contain ':' (the fields follow the last one).
  EXPECT_EQ(parse_rule("a:b|c:loss=0.5", "r").pattern, "a:b|c");
}

void expect_refused(const std::string& text, const std::string& field) {
  try {
    (void)parse_rule(text, "--rule 3");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const RuleError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--rule 3"), std::string::npos) << what;
    EXPECT_NE(what.find(text), std::string::npos) << what;
    EXPECT_NE(what.find(field), std::string::npos) << "expected '" << field << "' in: " << what;
  }
}

TEST(RelayFaultModel, InvalidRulesRefusedWithTheirFieldNamed) {
  expect_refused("X:loss=1.5", "loss");
  expect_refused("X:datagram_loss=1.01", "datagram_loss");
  expect_refused("X:datagram_loss=-0.05", "datagram_loss");
  expect_refused("X:loss=-0.1", "loss");
  expect_refused("X:loss=nan", "loss");
  expect_refused("X:duplicate=2", "duplicate");
  expect_refused("X:reorder=-1", "reorder");
  expect_refused("X:delay=-0.001", "delay");
  expect_refused("X:delay=inf", "delay");
  expect_refused("X:jitter=1e9", "jitter");
  expect_refused("X:reorder=0.1,hold=0", "hold");
  expect_refused("X:loss=abc", "loss");
  expect_refused("X:loss=0.1x", "loss");
  expect_refused("X:lose=0.1", "lose");
  expect_refused("X:loss=0.1,loss=0.2", "given twice");
  expect_refused("X:loss", "expected key=value");
  expect_refused("X:loss=0.1,", "empty field");
  expect_refused("X", "no ':'");
  expect_refused(":loss=0.1", "regex is empty");
  expect_refused("X[:loss=0.1", "not a valid regex");
  FaultRule bad;
  bad.text = "built";
  bad.pattern = "X";
  bad.loss = 3.0;
  EXPECT_THROW(FaultModel({bad}, 1), RuleError);
}

TEST(RelayFaultModel, RulesFileErrorsNameFileAndLine) {
  const std::string path = ::testing::TempDir() + "relay_rules_test.txt";
  {
    std::ofstream f(path);
    f << "# comment\n\nARM_STATE:loss=0.1\nARM_COMMAND:delay=-1\n";
  }
  try {
    (void)arm::relay::read_rules_file(path);
    ADD_FAILURE() << "accepted";
  } catch (const RuleError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("delay"), std::string::npos) << e.what();
  }
  {
    std::ofstream f(path);
    f << "# comment\nARM_STATE:loss=0.1\n  \nARM_.*:delay=0.002,jitter=0.001\n";
  }
  const auto rules = arm::relay::read_rules_file(path);
  ASSERT_EQ(rules.size(), 2U);
  EXPECT_EQ(rules[1].jitter, 0.001);
  EXPECT_THROW((void)arm::relay::read_rules_file(path + ".missing"), RuleError);
}

}  // namespace

namespace {

// ---- datagram_loss: LCM's fragmentation of large messages (lcm/udpm_util.h, lcm_udpm.c 1.3.1)

const std::string kReference = "panda/ARM_REFERENCE";  // 19 characters, framed with a NUL: 20

TEST(RelayFaultModel, DatagramCountFollowsLcmUdpmFraming) {
  // One datagram while strlen(channel) + 1 + size <= LCM_SHORT_MESSAGE_MAX_SIZE = 65499.
  EXPECT_EQ(arm::relay::kLcmShortMessageMaxSize, 65499U);
  EXPECT_EQ(arm::relay::kLcmFragmentMaxPayload, 65487U);
  EXPECT_EQ(lcm_datagrams(kReference, 0), 1U);
  EXPECT_EQ(lcm_datagrams(kReference, 65499 - 20), 1U);
  // Larger: fragments of LCM_FRAGMENT_MAX_PAYLOAD = 65487 bytes of (channel, NUL, payload).
  EXPECT_EQ(lcm_datagrams(kReference, 65499 - 20 + 1), 2U);
  EXPECT_EQ(lcm_datagrams(kReference, 2 * 65487 - 20), 2U);
  EXPECT_EQ(lcm_datagrams(kReference, 2 * 65487 - 20 + 1), 3U);
  // The channel name counts: the same payload on a longer name crosses the boundary.
  EXPECT_EQ(lcm_datagrams("X", 65499 - 2), 1U);
  EXPECT_EQ(lcm_datagrams("XY", 65499 - 2), 2U);
  // 20,000 knots of the 7-DOF arm: 180 bytes each (t, num_joints, q, qd, qdd) = 3.6 MB.
  EXPECT_EQ(lcm_datagrams(kReference, 3600000), 55U);  // ceil(3600020 / 65487)
}

TEST(RelayFaultModel, DatagramLossDropRateWithinFiveSigmaOfOneMinusSurvivalToTheF) {
  // P = 5 % per datagram: a one-datagram message is lost 5 % of the time, one of 55 datagrams
  // 1 - 0.95^55 = 94 %. Binomial 5-sigma bounds over 10000 messages (five_sigma above).
  for (const std::size_t size : {std::size_t{100}, std::size_t{200000}, std::size_t{3600000}}) {
    FaultModel m = model_of(kReference + ":datagram_loss=0.05");
    const auto f = static_cast<double>(lcm_datagrams(kReference, size));
    const double p = 1.0 - std::pow(0.95, f);
    int dropped = 0;
    int by_datagram = 0;
    for (int i = 0; i < kN; ++i) {
      const Decision d = m.decide(kReference, i * kPeriod, 0, size);
      EXPECT_EQ(static_cast<double>(d.datagrams), f);
      if (d.releases.empty()) {
        ++dropped;
        by_datagram += d.datagram_dropped ? 1 : 0;
      }
    }
    EXPECT_NEAR(dropped, p * kN, five_sigma(p, kN)) << size << " bytes, " << f << " datagrams";
    EXPECT_EQ(by_datagram, dropped) << "with loss = 0 every drop is a datagram loss";
  }
}

TEST(RelayFaultModel, LossAndDatagramLossAreIndependentAndCountedApart) {
  // loss 0.2 and datagram_loss 0.05 on 3 datagrams: message losses 0.2, datagram losses
  // 0.8 (1 - 0.95^3) = 0.1141, each within its binomial 5-sigma bound over 10000 messages.
  FaultModel m = model_of(kReference + ":loss=0.2,datagram_loss=0.05");
  const std::size_t size = 2 * arm::relay::kLcmFragmentMaxPayload;  // 3 datagrams with the channel
  ASSERT_EQ(lcm_datagrams(kReference, size), 3U);
  int message_lost = 0;
  int datagram_lost = 0;
  for (int i = 0; i < kN; ++i) {
    const Decision d = m.decide(kReference, i * kPeriod, 0, size);
    if (!d.releases.empty()) continue;
    (d.datagram_dropped ? datagram_lost : message_lost) += 1;
  }
  const double p_datagram = 0.8 * (1.0 - std::pow(0.95, 3.0));
  EXPECT_NEAR(message_lost, 0.2 * kN, five_sigma(0.2, kN));
  EXPECT_NEAR(datagram_lost, p_datagram * kN, five_sigma(p_datagram, kN));
}

TEST(RelayFaultModel, DatagramLossKeepsSixDrawsPerMessage) {
  // The sizes of earlier messages change which of them are dropped, never the draws of later
  // ones: message k's jitter is the same whatever the sizes before it (and whether it survived).
  std::vector<double> a;
  std::vector<double> b;
  for (int run = 0; run < 2; ++run) {
    FaultModel m = model_of(kReference + ":datagram_loss=0.05,jitter=0.01");
    for (int i = 0; i < 2000; ++i) {
      const std::size_t size = i % 2 == 0 ? 10 : (run == 0 ? 100 : 3600000);
      const Decision d = m.decide(kReference, 0.0, 0, size);
      if (i % 2 == 0) (run == 0 ? a : b).push_back(d.releases.empty() ? -1.0 : d.releases[0].time);
    }
  }
  EXPECT_EQ(a, b);
  // And with datagram_loss = 0 a rule decides as before the key existed: loss alone.
  FaultModel plain = model_of("X:loss=0.3");
  FaultModel sized = model_of("X:loss=0.3");
  for (int i = 0; i < kN; ++i) {
    ASSERT_EQ(plain.decide("X", 0.0).releases.size(),
              sized.decide("X", 0.0, 0, 3600000).releases.size());
  }
}

TEST(RelayFaultModel, DatagramLossOneDropsEverythingZeroNothing) {
  FaultModel all = model_of(kReference + ":datagram_loss=1");
  FaultModel none = model_of(kReference + ":datagram_loss=0");
  for (int i = 0; i < 1000; ++i) {
    EXPECT_TRUE(all.decide(kReference, 0.0, 0, 10).releases.empty());
    EXPECT_EQ(none.decide(kReference, 0.0, 0, 3600000).releases.size(), 1U);
  }
}

}  // namespace
