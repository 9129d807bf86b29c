// LiveSequence (messages/include/arm/messages/live_sequence.hpp): the controller's rules for its
// plant's state seqs, rule by rule. Seqs are integers and `now` is given by the test, so every
// comparison is exact (no tolerance).
#include "arm/messages/live_sequence.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <stdexcept>

namespace {

using arm::messages::LiveSequence;
using arm::messages::LiveSequenceOptions;
using arm::messages::SeqVerdict;

constexpr std::int64_t kPlant = 2001;
constexpr double kPeriod = 1e-3;  // [s] the genuine stream's period (1 kHz)

LiveSequence make(std::int64_t max_jump = 1000, double timeout = 0.1) {
  return LiveSequence({.max_jump = max_jump, .timeout = timeout});
}

// Feeds seqs [from, to) of kPlant, one per period starting at t; returns the time after.
double stream(LiveSequence& s, std::int64_t from, std::int64_t to, double t) {
  for (std::int64_t k = from; k < to; ++k, t += kPeriod) {
    const SeqVerdict v = s.offer(kPlant, k, t);
    EXPECT_TRUE(LiveSequence::accepted(v)) << "seq " << k << ": " << seq_verdict_name(v);
  }
  return t;
}

TEST(LiveSequence, TheFirstMessageAndANewSessionStartTheStream) {
  LiveSequence s = make();
  EXPECT_EQ(s.offer(kPlant, 500, 0.0), SeqVerdict::kFirst) << "any seq starts a stream";
  EXPECT_EQ(s.offer(kPlant, 501, 0.001), SeqVerdict::kNext);
  EXPECT_EQ(s.offer(kPlant + 1, 0, 0.002), SeqVerdict::kFirst) << "a restarted plant";
  EXPECT_EQ(s.sender(), kPlant + 1);
  EXPECT_EQ(s.newest(), 0);
}

// A plant restarted with its fixed sender id: the same sender, a new session_nonce, seqs from 0
// again while the earlier start's stream is still live. A new session at once (rule 1), not a
// stream of older seqs waiting for the timeout and a re-sync.
TEST(LiveSequence, ANewNonceOfTheSameSenderIsANewSessionAtOnce) {
  LiveSequence s = make();
  const double t = stream(s, 0, 50, 0.0);  // nonce 0: stream() passes none
  EXPECT_EQ(s.offer(kPlant, 0, t, 0x2222), SeqVerdict::kFirst);
  EXPECT_EQ(s.nonce(), 0x2222);
  EXPECT_EQ(s.newest(), 0);
  EXPECT_EQ(s.offer(kPlant, 1, t + kPeriod, 0x2222), SeqVerdict::kNext);
  EXPECT_EQ(s.offer(kPlant, 1, t + kPeriod, 0x2222), SeqVerdict::kRepeat);
  // The same nonce again is the same session: its rules hold (an older seq is refused).
  EXPECT_EQ(s.offer(kPlant, 0, t + 2 * kPeriod, 0x2222), SeqVerdict::kOlder);
}

// A forger who does not know the nonce: another nonce with a seq far ahead is no restart (a
// restart counts from 0 again) but a jump of the live stream, refused like any other.
TEST(LiveSequence, AnotherNonceWithASeqFarAheadIsASuspectJumpNotARestart) {
  LiveSequence s = make();
  const double t = stream(s, 0, 50, 0.0);
  EXPECT_EQ(s.offer(kPlant, 49 + 1'000'000'000, t, 0x9999), SeqVerdict::kSuspectJump);
  EXPECT_EQ(s.nonce(), 0) << "the stream keeps its nonce";
  EXPECT_EQ(s.offer(kPlant, 50, t + kPeriod), SeqVerdict::kNext) << "the genuine one goes on";
  // Within max_jump it is taken (by seq), and the stream then has that nonce; the genuine next
  // message, below it with another nonce, is a restart again: taken at once.
  EXPECT_EQ(s.offer(kPlant, 60, t + 2 * kPeriod, 0x9999), SeqVerdict::kNext);
  EXPECT_EQ(s.nonce(), 0x9999);
  EXPECT_EQ(s.offer(kPlant, 51, t + 3 * kPeriod), SeqVerdict::kFirst);
}

TEST(LiveSequence, RepeatsAndOlderSeqsAreNotTaken) {
  LiveSequence s = make();
  stream(s, 0, 10, 0.0);
  EXPECT_EQ(s.offer(kPlant, 9, 0.010), SeqVerdict::kRepeat);
  EXPECT_EQ(s.offer(kPlant, 3, 0.010), SeqVerdict::kOlder);
  EXPECT_EQ(s.newest(), 9);
}

TEST(LiveSequence, GapsWithinMaxJumpAreTaken) {
  LiveSequence s = make(1000);
  stream(s, 0, 10, 0.0);
  EXPECT_EQ(s.offer(kPlant, 1009, 0.02), SeqVerdict::kNext) << "1000 ahead: still a loss";
  EXPECT_EQ(s.offer(kPlant, 2010, 0.03), SeqVerdict::kSuspectJump) << "1001 ahead";
}

// The finding: one forged state with the plant's session and seq + 10^9. It is refused, and
// the genuine stream goes on as if it had not been sent.
TEST(LiveSequence, OneForgedSeqFarAheadDoesNotLockTheGenuineStreamOut) {
  LiveSequence s = make();
  double t = stream(s, 0, 100, 0.0);
  EXPECT_EQ(s.offer(kPlant, 1'000'000'000 + 99, t), SeqVerdict::kSuspectJump);
  EXPECT_EQ(s.candidate(), 1'000'000'099);
  t = stream(s, 100, 300, t);  // every genuine state after it is taken
  EXPECT_EQ(s.newest(), 299);
  EXPECT_EQ(s.candidate(), -1) << "taking a genuine state drops the candidate";
}

// Two consecutive forged states (a confirmed jump) are taken; the genuine stream, then refused
// as older, is followed again once the forged one has been silent for the timeout.
TEST(LiveSequence, AConfirmedForgedJumpHoldsTheStreamOffForTheTimeoutAtMost) {
  const double timeout = 0.1;
  LiveSequence s = make(1000, timeout);
  double t = stream(s, 0, 100, 0.0);
  const double forged_at = t;
  EXPECT_EQ(s.offer(kPlant, 1'000'000'000, t), SeqVerdict::kSuspectJump);
  EXPECT_EQ(s.offer(kPlant, 1'000'000'001, t), SeqVerdict::kConfirmedJump);
  std::int64_t k = 100;
  SeqVerdict v = SeqVerdict::kOlder;
  for (; v == SeqVerdict::kOlder; ++k, t += kPeriod) v = s.offer(kPlant, k, t);
  EXPECT_EQ(v, SeqVerdict::kResync);
  // The first genuine state at or after forged_at + timeout is taken (t was advanced once more
  // after it): the stream was held off for the timeout plus less than one period.
  EXPECT_GE(t - kPeriod, forged_at + timeout - 1e-12);
  EXPECT_LT(t - kPeriod, forged_at + timeout + kPeriod + 1e-12);
  EXPECT_EQ(s.newest(), k - 1);
  stream(s, k, k + 100, t);
}

TEST(LiveSequence, AJumpConfirmedByItsFollowUpIsTaken) {
  LiveSequence s = make(100);
  double t = stream(s, 0, 10, 0.0);
  // A cut shorter than the timeout: 500 states lost at once, then the stream goes on.
  EXPECT_EQ(s.offer(kPlant, 510, t), SeqVerdict::kSuspectJump);
  EXPECT_EQ(s.offer(kPlant, 512, t + kPeriod), SeqVerdict::kConfirmedJump) << "one more lost";
  stream(s, 513, 600, t + 2 * kPeriod);
}

TEST(LiveSequence, AJumpAfterTheStreamWentSilentIsACutNotSuspect) {
  LiveSequence s = make(100, 0.1);
  stream(s, 0, 10, 0.0);
  EXPECT_EQ(s.offer(kPlant, 5000, 0.5), SeqVerdict::kNext);
}

TEST(LiveSequence, OneLateOrReplayedStateAfterACutDoesNotResync) {
  LiveSequence s = make(1000, 0.1);
  stream(s, 0, 100, 0.0);
  // 0.5 s of silence, then two old states (a delayed copy and a replay): not a track of three
  EXPECT_EQ(s.offer(kPlant, 40, 0.6), SeqVerdict::kOlder);
  EXPECT_EQ(s.offer(kPlant, 20, 0.6), SeqVerdict::kOlder) << "not continuing the track";
  EXPECT_EQ(s.offer(kPlant, 50, 0.6), SeqVerdict::kOlder) << "a track of two";
  EXPECT_EQ(s.offer(kPlant, 51, 0.6), SeqVerdict::kResync) << "three: a stream is alive below";
}

TEST(LiveSequence, LockstepResendsOfTheGenuineStateResyncAfterAForgedJump) {
  // In lockstep the plant re-sends its unanswered state with the same seq.
  LiveSequence s = make(1000, 0.1);
  double t = stream(s, 0, 10, 0.0);
  EXPECT_EQ(s.offer(kPlant, 500'000, t), SeqVerdict::kSuspectJump);
  EXPECT_EQ(s.offer(kPlant, 500'001, t), SeqVerdict::kConfirmedJump);
  EXPECT_EQ(s.offer(kPlant, 10, t + 0.05), SeqVerdict::kOlder);
  EXPECT_EQ(s.offer(kPlant, 10, t + 0.10), SeqVerdict::kOlder) << "a track of two";
  EXPECT_EQ(s.offer(kPlant, 10, t + 0.15), SeqVerdict::kResync);
  EXPECT_EQ(s.offer(kPlant, 11, t + 0.16), SeqVerdict::kNext);
}

TEST(LiveSequence, ExtremeSeqsNeitherOverflowNorLockOut) {
  constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
  constexpr auto kMin = std::numeric_limits<std::int64_t>::min();
  LiveSequence s = make();
  double t = stream(s, 0, 10, 0.0);
  EXPECT_EQ(s.offer(kPlant, kMax, t), SeqVerdict::kSuspectJump);
  EXPECT_EQ(s.offer(kPlant, kMin, t), SeqVerdict::kOlder);
  EXPECT_EQ(s.offer(kPlant, kMax, t), SeqVerdict::kSuspectJump) << "not above the candidate";
  t = stream(s, 10, 20, t);
  LiveSequence low = make();
  EXPECT_EQ(low.offer(kPlant, kMin, 0.0), SeqVerdict::kFirst);
  EXPECT_EQ(low.offer(kPlant, kMax, 0.0), SeqVerdict::kSuspectJump) << "2^64 - 1 ahead";
}

TEST(LiveSequence, BadOptionsAreErrors) {
  EXPECT_THROW(make(0), std::invalid_argument);
  EXPECT_THROW(make(10, 0.0), std::invalid_argument);
  EXPECT_THROW(make(10, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

}  // namespace
