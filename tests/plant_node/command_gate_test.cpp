// Every acceptance rule of the plant's CommandGate, in-process, with synthetic times.
// Times are exact binary fractions or compared against the timeout with a clear margin, so no
// tolerance is needed: every check here is an exact equality of codes, counts and seqs.
#include "command_gate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace arm::plant {
namespace {

constexpr std::int64_t kPlant = 1000;  // this plant's session
constexpr std::int64_t kCtrlA = 7;
constexpr std::int64_t kCtrlB = 8;
constexpr double kTimeout = 0.25;  // [s]

struct Fixture {
  CommandGate gate;
  std::vector<double> values;
  std::int64_t published = 0;
  double now = 1.0;

  explicit Fixture(ClockMode clock, bool motors = true, int dof = 3)
      : gate(CommandGateOptions{dof, motors, kTimeout, clock, 64}),
        values(static_cast<std::size_t>(dof), 0.5) {}

  [[nodiscard]] PlantView view() const { return PlantView{kPlant, published, now}; }

  CommandFields cmd(std::int64_t sender, std::int64_t seq, std::int64_t state_seq,
                    bool armed = true) {
    CommandFields c;
    c.sender_id = sender;
    c.seq = seq;
    c.state_seq = state_seq;
    c.state_sender_id = kPlant;
    c.armed = armed;
    c.mode = kModeTorque;
    c.values = values;
    return c;
  }
  Decision offer(const CommandFields& c) { return gate.offer(c, view()); }
};

void expect_refused(const Decision& d, Reason reason, const std::string& field) {
  EXPECT_EQ(d.verdict, Verdict::kRefused);
  EXPECT_EQ(d.reason, reason) << reason_name(d.reason) << ": " << d.text;
  EXPECT_EQ(d.field, field);
  EXPECT_FALSE(d.text.empty());
}

TEST(CommandGate, ReasonCodesEqualRefusalConstants) {
  // refusal_t.lcm: DECODE_FAILED 1 ... NOT_ALLOWED 10 (also static_assert-ed in plant_node.cpp).
  EXPECT_EQ(static_cast<int>(Reason::kDecodeFailed), 1);
  EXPECT_EQ(static_cast<int>(Reason::kSizeMismatch), 2);
  EXPECT_EQ(static_cast<int>(Reason::kNotFinite), 3);
  EXPECT_EQ(static_cast<int>(Reason::kOutOfRange), 4);
  EXPECT_EQ(static_cast<int>(Reason::kUnknownCode), 5);
  EXPECT_EQ(static_cast<int>(Reason::kStale), 7);
  EXPECT_EQ(static_cast<int>(Reason::kForeignSession), 8);
  EXPECT_EQ(static_cast<int>(Reason::kInconsistent), 9);
  EXPECT_EQ(static_cast<int>(Reason::kNotAllowed), 10);
  EXPECT_STREQ(reason_name(Reason::kForeignSession), "REASON_FOREIGN_SESSION");
}

TEST(CommandGate, StartsInFallbackWithoutCommandAndFirstArmedCommandTakesControl) {
  Fixture f(ClockMode::kRealtime);
  EXPECT_TRUE(f.gate.in_fallback());
  EXPECT_EQ(f.gate.fallback_cause(), FallbackCause::kNoCommand);
  EXPECT_EQ(f.gate.rearm_from_seq(), 0);
  EXPECT_FALSE(f.gate.has_command());
  EXPECT_EQ(f.gate.command_seq(), -1);
  EXPECT_EQ(f.gate.holder(), 0);
  const Decision d = f.offer(f.cmd(kCtrlA, 0, 0));
  ASSERT_TRUE(d.accepted()) << d.text;
  EXPECT_TRUE(d.rearmed);
  EXPECT_FALSE(f.gate.in_fallback());
  EXPECT_EQ(f.gate.holder(), kCtrlA);
  EXPECT_EQ(f.gate.command_seq(), 0);
  EXPECT_EQ(f.gate.command_sender(), kCtrlA);
  EXPECT_TRUE(f.gate.command_armed());
  EXPECT_EQ(f.gate.command_mode(), kModeTorque);
  EXPECT_EQ(f.gate.num_accepted(), 1);
  EXPECT_EQ(f.gate.num_refused(), 0);
}

TEST(CommandGate, RefusesBadHeader) {
  Fixture f(ClockMode::kRealtime);
  expect_refused(f.offer(f.cmd(0, 0, 0)), Reason::kOutOfRange, "sender_id");
  expect_refused(f.offer(f.cmd(-1, 0, 0)), Reason::kOutOfRange, "sender_id");
  expect_refused(f.offer(f.cmd(kCtrlA, -1, 0)), Reason::kOutOfRange, "seq");
  EXPECT_EQ(f.gate.num_refused(), 3);
}

TEST(CommandGate, RefusesWrongJointCount) {
  Fixture f(ClockMode::kRealtime);
  std::vector<double> two{0.0, 0.0}, four{0.0, 0.0, 0.0, 0.0}, none;
  for (auto* v : {&two, &four, &none}) {
    CommandFields c = f.cmd(kCtrlA, 0, 0);
    c.values = *v;
    expect_refused(f.offer(c), Reason::kSizeMismatch, "num_joints");
  }
  EXPECT_FALSE(f.gate.has_command());
}

TEST(CommandGate, RefusesNonFiniteArmedValuesNamingTheIndex) {
  Fixture f(ClockMode::kRealtime);
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    f.values = {0.0, 1.0, bad};
    expect_refused(f.offer(f.cmd(kCtrlA, 0, 0)), Reason::kNotFinite, "value[2]");
  }
  EXPECT_EQ(f.gate.num_refused(), 3);
  EXPECT_EQ(f.gate.holder(), 0);
}

TEST(CommandGate, UnarmedCommandMayCarryNaNBecauseItsValuesAreNotUsed) {
  Fixture f(ClockMode::kRealtime);
  f.values = {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
  const Decision d = f.offer(f.cmd(kCtrlA, 0, 0, /*armed=*/false));
  EXPECT_TRUE(d.accepted()) << d.text;
  EXPECT_TRUE(f.gate.in_fallback());
  EXPECT_EQ(f.gate.fallback_cause(), FallbackCause::kDisarmed);
  EXPECT_EQ(f.gate.holder(), 0);  // only an armed command makes a holder
}

TEST(CommandGate, RefusesUnknownMode) {
  Fixture f(ClockMode::kRealtime);
  for (int mode : {0, 3, -1}) {
    CommandFields c = f.cmd(kCtrlA, 0, 0);
    c.mode = mode;
    expect_refused(f.offer(c), Reason::kUnknownCode, "mode");
  }
}

TEST(CommandGate, VoltageModeNeedsMotors) {
  Fixture without(ClockMode::kRealtime, /*motors=*/false);
  CommandFields c = without.cmd(kCtrlA, 0, 0);
  c.mode = kModeVoltage;
  expect_refused(without.offer(c), Reason::kNotAllowed, "mode");
  Fixture with(ClockMode::kRealtime, /*motors=*/true);
  CommandFields v = with.cmd(kCtrlA, 0, 0);
  v.mode = kModeVoltage;
  EXPECT_TRUE(with.offer(v).accepted());
  EXPECT_EQ(with.gate.command_mode(), kModeVoltage);
}

TEST(CommandGate, StartGuardRefusesCommandsBeforeTheFirstState) {
  Fixture f(ClockMode::kLockstep);
  f.published = -1;
  expect_refused(f.offer(f.cmd(kCtrlA, 0, 0)), Reason::kNotAllowed, "");
  expect_refused(f.offer(f.cmd(kCtrlA, 1, -1)), Reason::kNotAllowed, "");
  f.published = 0;
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 2, 0)).accepted());
}

TEST(CommandGate, RefusesCommandsForAnotherPlantSession) {
  Fixture f(ClockMode::kRealtime);
  CommandFields c = f.cmd(kCtrlA, 0, 0);
  c.state_sender_id = kPlant + 1;  // a previous plant process
  expect_refused(f.offer(c), Reason::kForeignSession, "state_sender_id");
  c.state_sender_id = 0;
  expect_refused(f.offer(c), Reason::kForeignSession, "state_sender_id");
}

TEST(CommandGate, RefusesCommandsForAnEarlierStartOfThisPlantSession) {
  // A plant restarted with the same fixed sender_id: commands computed for the earlier start
  // name the right session but the earlier start's nonce. Refused in both clocks, counted, and
  // never applied; the command echoing this start's nonce is accepted.
  for (const ClockMode clock : {ClockMode::kRealtime, ClockMode::kLockstep}) {
    Fixture f(clock);
    PlantView v = f.view();
    v.nonce = 0x1234;  // this start
    CommandFields c = f.cmd(kCtrlA, 0, 0);
    c.state_nonce = 0x4321;  // the earlier start's
    expect_refused(f.gate.offer(c, v), Reason::kForeignSession, "state_nonce");
    c.seq = 1;
    c.state_nonce = 0;  // a command that echoes no nonce
    expect_refused(f.gate.offer(c, v), Reason::kForeignSession, "state_nonce");
    EXPECT_EQ(f.gate.num_refused(), 2);
    EXPECT_EQ(f.gate.num_accepted(), 0);
    EXPECT_FALSE(f.gate.has_command());
    c.seq = 2;
    c.state_nonce = v.nonce;
    EXPECT_TRUE(f.gate.offer(c, v).accepted());
  }
}

TEST(CommandGate, RefusesStaleAndReorderedSeqAndIgnoresAnExactReSend) {
  Fixture f(ClockMode::kRealtime);
  f.published = 10;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 5, 8)).accepted());
  expect_refused(f.offer(f.cmd(kCtrlA, 4, 9)), Reason::kStale, "seq");  // reordered
  expect_refused(f.offer(f.cmd(kCtrlA, 5, 9)), Reason::kStale, "seq");  // reused seq, other content
  const Decision dup = f.offer(f.cmd(kCtrlA, 5, 8));                    // the same message again
  EXPECT_EQ(dup.verdict, Verdict::kIgnoredDuplicate);
  EXPECT_EQ(f.gate.num_duplicates(), 1);
  EXPECT_EQ(f.gate.num_refused(), 2);
  EXPECT_EQ(f.gate.command_seq(), 5);
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 9, 10)).accepted());  // gaps are fine (loss)
  EXPECT_EQ(f.gate.num_accepted(), 2);
}

TEST(CommandGate, ANewSenderStartsItsOwnSeqCount) {
  Fixture f(ClockMode::kRealtime);
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 100, 0, /*armed=*/false)).accepted());
  // B (no holder: A never armed) may start at 0.
  EXPECT_TRUE(f.offer(f.cmd(kCtrlB, 0, 0, /*armed=*/false)).accepted());
}

TEST(CommandGate, OneControllerSessionAtATime) {
  Fixture f(ClockMode::kRealtime);
  f.published = 3;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 0, 3)).accepted());
  EXPECT_EQ(f.gate.holder(), kCtrlA);
  f.now += 0.1;
  expect_refused(f.offer(f.cmd(kCtrlB, 0, 3)), Reason::kForeignSession, "sender_id");
  expect_refused(f.offer(f.cmd(kCtrlB, 1, 3, /*armed=*/false)), Reason::kForeignSession,
                 "sender_id");
  // A keeps talking (0.2 s after its first command, within the timeout): its silence restarts.
  f.now += 0.1;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 1, 3)).accepted());
  f.now += kTimeout - 0.0625;  // 0.1875 s of silence < 0.25 s
  expect_refused(f.offer(f.cmd(kCtrlB, 2, 3)), Reason::kForeignSession, "sender_id");
  f.now += 0.125;  // 0.3125 s of silence >= 0.25 s
  // The silence has tripped the watchdog (offer() runs it first, even when no tick came in
  // between), so B takes over only through the fallback and a re-arm: its command answering a
  // state from before the fallback is refused, ...
  expect_refused(f.offer(f.cmd(kCtrlB, 3, 3)), Reason::kNotAllowed, "armed");
  EXPECT_TRUE(f.gate.in_fallback());
  EXPECT_EQ(f.gate.num_watchdog_trips(), 1);
  EXPECT_EQ(f.gate.holder(), kCtrlA);
  // ... and its answer to the first state showing the fallback re-arms and takes over.
  f.published = 4;
  const Decision d = f.offer(f.cmd(kCtrlB, 4, 4));
  EXPECT_TRUE(d.accepted()) << d.text;
  EXPECT_TRUE(d.rearmed);
  EXPECT_EQ(f.gate.holder(), kCtrlB);
  // Now A is the foreign one.
  expect_refused(f.offer(f.cmd(kCtrlA, 2, 3)), Reason::kForeignSession, "sender_id");
}

TEST(CommandGate, AHolderSendingOnlyBadCommandsCountsAsSilent) {
  Fixture f(ClockMode::kRealtime);
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 0, 0)).accepted());
  f.values = {0.0, std::numeric_limits<double>::quiet_NaN(), 0.0};
  for (int k = 1; k <= 4; ++k) {
    f.now += 0.125;
    expect_refused(f.offer(f.cmd(kCtrlA, k, 0)), Reason::kNotFinite, "value[1]");
  }
  f.values = {0.0, 0.0, 0.0};
  // 0.5 s since A's last valid command: its bad commands did not keep the watchdog quiet (it
  // tripped in offer() once the silence reached the timeout), and B may take over answering a
  // state that shows the fallback.
  EXPECT_TRUE(f.gate.in_fallback());
  EXPECT_EQ(f.gate.num_watchdog_trips(), 1);
  f.published = 1;
  EXPECT_TRUE(f.offer(f.cmd(kCtrlB, 0, 1)).accepted());
  EXPECT_EQ(f.gate.holder(), kCtrlB);
}

TEST(CommandGate, LockstepAcceptsOnlyOneAnswerToThePendingState) {
  Fixture f(ClockMode::kLockstep);
  f.published = 4;
  expect_refused(f.offer(f.cmd(kCtrlA, 0, 3)), Reason::kStale, "state_seq");  // old state
  expect_refused(f.offer(f.cmd(kCtrlA, 1, 5)), Reason::kStale, "state_seq");  // not yet published
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 2, 4)).accepted());
  expect_refused(f.offer(f.cmd(kCtrlA, 3, 4)), Reason::kStale, "state_seq");  // second answer to 4
  EXPECT_EQ(f.gate.offer(f.cmd(kCtrlA, 2, 4), f.view()).verdict,
            Verdict::kIgnoredDuplicate);  // re-send
  f.published = 5;
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 4, 5)).accepted());
  EXPECT_EQ(f.gate.num_refused(), 3);
}

TEST(CommandGate, RealtimeAcceptsAnswersToOlderStatesButNotToFutureOnes) {
  Fixture f(ClockMode::kRealtime);
  f.published = 50;
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 0, 0)).accepted());  // latency: computed from state 0
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 1, 50)).accepted());
  expect_refused(f.offer(f.cmd(kCtrlA, 2, 51)), Reason::kInconsistent, "state_seq");
  expect_refused(f.offer(f.cmd(kCtrlA, 3, -1)), Reason::kOutOfRange, "state_seq");
}

TEST(CommandGate, WatchdogTripsAfterTheTimeoutAndOnlyExplicitReArmLeavesTheFallback) {
  Fixture f(ClockMode::kRealtime);
  f.published = 10;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 0, 10)).accepted());
  const std::uint64_t epoch = f.gate.fallback_epoch();
  f.now += kTimeout - 0.0625;
  EXPECT_FALSE(f.gate.watchdog(f.view()));
  EXPECT_FALSE(f.gate.in_fallback());
  f.now += 0.0625;  // exactly the timeout
  EXPECT_TRUE(f.gate.watchdog(f.view()));
  EXPECT_TRUE(f.gate.in_fallback());
  EXPECT_EQ(f.gate.fallback_cause(), FallbackCause::kWatchdog);
  EXPECT_EQ(f.gate.num_watchdog_trips(), 1);
  EXPECT_EQ(f.gate.fallback_epoch(), epoch + 1);
  EXPECT_EQ(f.gate.rearm_from_seq(), 11);  // the next state published shows the flag
  f.now += 1.0;
  EXPECT_FALSE(f.gate.watchdog(f.view()));  // one trip per engagement
  EXPECT_EQ(f.gate.num_watchdog_trips(), 1);

  // The controller wakes up with commands computed from states before the fallback: not a re-arm.
  f.published = 12;
  expect_refused(f.offer(f.cmd(kCtrlA, 1, 9)), Reason::kNotAllowed, "armed");
  expect_refused(f.offer(f.cmd(kCtrlA, 2, 10)), Reason::kNotAllowed, "armed");
  EXPECT_TRUE(f.gate.in_fallback());
  EXPECT_EQ(f.gate.command_seq(), 0);  // refusals leave the held command alone
  // Answering state 11 (the first with the flag) re-arms.
  const Decision d = f.offer(f.cmd(kCtrlA, 3, 11));
  EXPECT_TRUE(d.accepted()) << d.text;
  EXPECT_TRUE(d.rearmed);
  EXPECT_FALSE(f.gate.in_fallback());
  EXPECT_EQ(f.gate.fallback_cause(), FallbackCause::kNone);
}

TEST(CommandGate, DisarmEngagesTheFallbackWithoutCountingATrip) {
  Fixture f(ClockMode::kRealtime);
  f.published = 20;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 0, 20)).accepted());
  f.published = 22;
  const Decision off = f.offer(f.cmd(kCtrlA, 1, 21, /*armed=*/false));
  ASSERT_TRUE(off.accepted());
  EXPECT_TRUE(off.engaged_fallback);
  EXPECT_EQ(f.gate.fallback_cause(), FallbackCause::kDisarmed);
  EXPECT_EQ(f.gate.num_watchdog_trips(), 0);
  EXPECT_EQ(f.gate.rearm_from_seq(), 23);
  EXPECT_FALSE(f.gate.command_armed());
  EXPECT_EQ(f.gate.holder(), kCtrlA);  // still holds the plant
  // More unarmed commands keep the fallback and do not move the re-arm seq.
  f.published = 25;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 2, 24, false)).accepted());
  EXPECT_EQ(f.gate.rearm_from_seq(), 23);
  // An armed command answering state 22 (published before the disarm took effect) is refused.
  expect_refused(f.offer(f.cmd(kCtrlA, 3, 22)), Reason::kNotAllowed, "armed");
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 4, 23)).rearmed);
}

TEST(CommandGate, LockstepDisarmThenReArmOnTheNextState) {
  Fixture f(ClockMode::kLockstep);
  f.published = 0;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 0, 0)).accepted());
  f.published = 1;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 1, 1, false)).engaged_fallback);
  EXPECT_EQ(f.gate.rearm_from_seq(), 2);
  f.published = 2;  // the plant stepped with its fallback and published state 2 with the flag
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 2, 2)).rearmed);
}

TEST(CommandGate, LockstepWatchdogNeverTrips) {
  Fixture f(ClockMode::kLockstep);
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 0, 0)).accepted());
  f.now += 100.0;
  EXPECT_FALSE(f.gate.watchdog(f.view()));
  EXPECT_FALSE(f.gate.in_fallback());
}

TEST(CommandGate, ResetDropsTheHeldCommandAndNeedsAReArm) {
  Fixture f(ClockMode::kRealtime);
  f.published = 5;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 0, 5)).accepted());
  const std::uint64_t epoch = f.gate.fallback_epoch();
  f.gate.reset(f.view());
  EXPECT_TRUE(f.gate.in_fallback());
  EXPECT_EQ(f.gate.fallback_cause(), FallbackCause::kNoCommand);
  EXPECT_FALSE(f.gate.has_command());
  EXPECT_EQ(f.gate.command_seq(), -1);
  EXPECT_EQ(f.gate.fallback_epoch(), epoch + 1);
  EXPECT_EQ(f.gate.holder(), kCtrlA);
  expect_refused(f.offer(f.cmd(kCtrlA, 1, 5)), Reason::kNotAllowed, "armed");
  f.published = 6;
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 2, 6)).rearmed);
  // The seq memory survives the reset.
  expect_refused(f.offer(f.cmd(kCtrlA, 1, 6)), Reason::kStale, "seq");
}

TEST(CommandGate, RefusalOrderIsTheDocumentedOne) {
  // A command that breaks several rules is refused for the first one in the list.
  Fixture f(ClockMode::kLockstep, /*motors=*/false);
  f.published = -1;
  f.values = {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
  CommandFields c = f.cmd(kCtrlA, 0, 7);
  c.mode = kModeVoltage;
  c.state_sender_id = 1;
  expect_refused(f.offer(c), Reason::kNotFinite, "value[0]");
  f.values = {0.0, 0.0, 0.0};
  expect_refused(f.offer(c), Reason::kNotAllowed, "mode");
  c.mode = kModeTorque;
  expect_refused(f.offer(c), Reason::kNotAllowed, "");  // start guard
  f.published = 0;
  expect_refused(f.offer(c), Reason::kForeignSession, "state_sender_id");
  c.state_sender_id = kPlant;
  expect_refused(f.offer(c), Reason::kStale, "state_seq");
}

TEST(CommandGate, RemembersAtMostTheConfiguredNumberOfSenders) {
  CommandGate gate(CommandGateOptions{1, false, kTimeout, ClockMode::kRealtime, 2});
  const std::vector<double> v{0.0};
  auto c = [&](std::int64_t sender, std::int64_t seq) {
    CommandFields f;
    f.sender_id = sender;
    f.seq = seq;
    f.state_seq = 0;
    f.state_sender_id = kPlant;
    f.armed = false;
    f.mode = kModeTorque;
    f.values = v;
    return f;
  };
  const PlantView view{kPlant, 0, 0.0};
  ASSERT_TRUE(gate.offer(c(1, 5), view).accepted());
  ASSERT_TRUE(gate.offer(c(2, 5), view).accepted());
  ASSERT_TRUE(gate.offer(c(3, 5), view).accepted());  // evicts sender 1 (least recently used)
  EXPECT_EQ(gate.offer(c(2, 4), view).reason, Reason::kStale);
  EXPECT_EQ(gate.offer(c(3, 4), view).reason, Reason::kStale);
  EXPECT_TRUE(gate.offer(c(1, 4), view).accepted());  // forgotten: treated as a new session
}

// Forged commands (check 8 by messages::LiveSequence): an unsigned copy of the holder's command
// with its session id and a seq far ahead, as anyone on the bus can send without --auth-key.
// Before the rule, one such command was accepted and made every genuine command after it
// "older" (REASON_STALE) for good. Times step by 1/1024 s (exact binary fractions).
constexpr std::int64_t kForgedJump = 1'000'000'000;  // [-] the forger's seq: genuine + this
constexpr double kTick = 1.0 / 1024;                 // [s] the genuine controller's period

TEST(CommandGate, OneForgedCommandFarAheadIsRefusedAndCostsTheControllerNothing) {
  for (const ClockMode clock : {ClockMode::kRealtime, ClockMode::kLockstep}) {
    Fixture f(clock);
    f.published = 10;
    ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 5, 10)).accepted());
    f.published = 11;
    f.now += kTick;
    // The forger answers the pending state first, with A's session and seq + 10^9.
    const Decision forged = f.offer(f.cmd(kCtrlA, 5 + kForgedJump, 11));
    expect_refused(forged, Reason::kOutOfRange, "seq");
    EXPECT_NE(forged.text.find("forged"), std::string::npos) << forged.text;
    EXPECT_EQ(f.gate.command_seq(), 5) << "the forged command was applied";
    // The genuine stream goes on as if nothing had happened: 0 commands lost.
    for (std::int64_t k = 6; k < 12; ++k) {
      const Decision d = f.offer(f.cmd(kCtrlA, k, f.published));
      EXPECT_TRUE(d.accepted()) << "genuine seq " << k << ": " << reason_name(d.reason) << " "
                                << d.text;
      ++f.published;
      f.now += kTick;
    }
    EXPECT_EQ(f.gate.num_refused(), 1);
    EXPECT_EQ(f.gate.num_seq_jumps_refused(), 1);
    EXPECT_EQ(f.gate.num_seq_resyncs(), 0);
    EXPECT_EQ(f.gate.num_watchdog_trips(), 0);
  }
}

TEST(CommandGate, ForgedCommandsThatConfirmTheirJumpHoldTheControllerOffForTheTimeoutAtMost) {
  // Two consecutive forged commands: the second confirms the jump of the first and is taken
  // (unsigned, it is indistinguishable from a genuine one). The genuine commands are then
  // "older" until the forged stream has been silent for the watchdog timeout; by then the
  // watchdog has tripped, and the first genuine answer to a state showing the fallback re-arms.
  Fixture f(ClockMode::kRealtime);
  f.published = 10;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 5, 10)).accepted());
  f.now += kTick;
  expect_refused(f.offer(f.cmd(kCtrlA, 5 + kForgedJump, 10)), Reason::kOutOfRange, "seq");
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 6 + kForgedJump, 10)).accepted()) << "the confirmation";
  const double forged_at = f.now;
  double taken_at = -1.0;
  std::int64_t seq = 6;
  for (int k = 0; k < 1000 && taken_at < 0.0; ++k, ++seq) {
    f.now += kTick;
    ++f.published;
    const Decision d = f.offer(f.cmd(kCtrlA, seq, f.published));
    if (d.accepted()) {
      taken_at = f.now;
      EXPECT_TRUE(d.rearmed) << "taken again only through the fallback";
    } else if (f.now - forged_at < kTimeout) {
      EXPECT_EQ(d.reason, Reason::kStale) << d.text;  // older than the forged newest
    }
  }
  ASSERT_GT(taken_at, 0.0) << "the genuine controller was locked out";
  // Exact in ticks: the timeout (256 ticks), then one tick for the answer to the state that
  // shows the fallback (the one in the tick the watchdog trips answers a state before it).
  EXPECT_GE(taken_at - forged_at, kTimeout);
  EXPECT_LE(taken_at - forged_at, kTimeout + 2 * kTick);
  EXPECT_EQ(f.gate.num_watchdog_trips(), 1);
  EXPECT_EQ(f.gate.num_seq_jumps_refused(), 1);
  EXPECT_EQ(f.gate.num_seq_resyncs(), 1);
  EXPECT_EQ(f.gate.command_seq(), seq - 1);
  // ... and the stream continues from there.
  f.now += kTick;
  ++f.published;
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, seq, f.published)).accepted());
}

TEST(CommandGate, ReplaysAndReorderedCommandsAreStillRefusedAroundAForgedJump) {
  Fixture f(ClockMode::kRealtime);
  f.published = 10;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 5, 8)).accepted());
  f.now += kTick;
  expect_refused(f.offer(f.cmd(kCtrlA, 5 + kForgedJump, 10)), Reason::kOutOfRange, "seq");
  expect_refused(f.offer(f.cmd(kCtrlA, 4, 9)), Reason::kStale, "seq");          // reordered
  expect_refused(f.offer(f.cmd(kCtrlA, 5, 9)), Reason::kStale, "seq");          // reused seq
  EXPECT_EQ(f.offer(f.cmd(kCtrlA, 5, 8)).verdict, Verdict::kIgnoredDuplicate);  // a re-send
  // Replays do not re-synchronise a live stream, however many.
  for (int k = 0; k < 5; ++k) expect_refused(f.offer(f.cmd(kCtrlA, 3, 9)), Reason::kStale, "seq");
  EXPECT_EQ(f.gate.command_seq(), 5);
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 6, 10)).accepted());
}

TEST(CommandGate, AJumpAfterTheControllerWasSilentForTheTimeoutIsACut) {
  // Not suspect: a controller cut off for longer than the watchdog timeout comes back with a
  // seq far ahead (it kept counting), through the fallback and a re-arm as after any trip.
  Fixture f(ClockMode::kRealtime);
  f.published = 10;
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 5, 10)).accepted());
  f.now += kTimeout + 0.125;
  f.published = 500;
  ASSERT_TRUE(f.gate.watchdog(f.view()));
  f.published = 501;
  const Decision d = f.offer(f.cmd(kCtrlA, 5 + kForgedJump, 501));
  EXPECT_TRUE(d.accepted()) << reason_name(d.reason) << " " << d.text;
  EXPECT_TRUE(d.rearmed);
}

// The late-command rule (check 10, realtime, max_command_age > 0). Times are binary fractions
// (1/64 s steps, a 1/8 s age limit), so every comparison is exact.
struct LateFixture : Fixture {
  static constexpr double kAge = 0.125;  // [s]
  explicit LateFixture(ClockMode clock) : Fixture(clock) {
    gate = CommandGate(CommandGateOptions{3, true, kTimeout, clock, 64, kAge});
  }
  void publish() {  // the next state, now
    ++published;
    gate.published(published, now);
  }
};

TEST(CommandGate, RealtimeRefusesACommandAnsweringAStateOlderThanMaxCommandAge) {
  LateFixture f(ClockMode::kRealtime);
  f.publish();  // state 1 at t = 1
  f.now += 0.0625;
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 0, 1)).accepted()) << "1/16 s old";
  f.now += 0.0625;  // state 1 is exactly kAge old: still fresh
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 1, 1)).accepted());
  f.now += 0.015625;
  const Decision d = f.offer(f.cmd(kCtrlA, 2, 1));
  expect_refused(d, Reason::kStale, "state_seq");
  EXPECT_NE(d.text.find("late"), std::string::npos) << d.text;
  EXPECT_EQ(f.gate.command_seq(), 1) << "a refusal leaves the held command";
  f.publish();  // state 2, now
  EXPECT_TRUE(f.offer(f.cmd(kCtrlA, 3, 2)).accepted()) << "a fresh answer is taken again";
  expect_refused(f.offer(f.cmd(kCtrlA, 4, 1)), Reason::kStale, "state_seq");
}

TEST(CommandGate, LateCommandsDoNotFeedTheWatchdogAndCannotReArm) {
  LateFixture f(ClockMode::kRealtime);
  f.publish();
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 0, 1)).accepted());
  // From now on every command answers a state published 10/64 s (> kAge) before it arrives.
  std::int64_t seq = 1;
  for (int k = 0; k < 64; ++k) {
    f.publish();
    f.now += 0.015625;
    if (f.published > 9) {
      expect_refused(f.offer(f.cmd(kCtrlA, seq++, f.published - 9)), Reason::kStale, "state_seq");
    }
  }
  EXPECT_TRUE(f.gate.in_fallback()) << "1 s of late commands only: the watchdog tripped";
  EXPECT_EQ(f.gate.num_watchdog_trips(), 1);
  EXPECT_EQ(f.gate.holder(), kCtrlA) << "a late controller still holds its session";
  // A late answer to a state after the trip is still late: no re-arm.
  expect_refused(f.offer(f.cmd(kCtrlA, seq++, f.published - 9)), Reason::kStale, "state_seq");
  EXPECT_TRUE(f.gate.in_fallback());
  const Decision d = f.offer(f.cmd(kCtrlA, seq++, f.published));
  EXPECT_TRUE(d.accepted()) << d.text;
  EXPECT_TRUE(d.rearmed) << "a fresh answer to a state showing the fallback re-arms";
}

TEST(CommandGate, MaxCommandAgeDoesNotApplyInLockstepOrWhenZero) {
  LateFixture lock(ClockMode::kLockstep);
  lock.publish();
  lock.now += 10.0;  // the plant waits for the answer as long as it takes
  EXPECT_TRUE(lock.offer(lock.cmd(kCtrlA, 0, 1)).accepted());
  Fixture off(ClockMode::kRealtime);  // max_command_age 0: no limit, published() not needed
  off.published = 1;
  off.gate.published(1, off.now);
  off.now += 0.0625;
  EXPECT_TRUE(off.offer(off.cmd(kCtrlA, 0, 1)).accepted());
  off.now += 0.1875;  // (below the watchdog timeout, above LateFixture's limit)
  off.gate.published(2, off.now);
  off.published = 2;
  EXPECT_TRUE(off.offer(off.cmd(kCtrlA, 1, 1)).accepted()) << "0.25 s old, no limit";
}

TEST(CommandGate, ALateCommandIsRefusedBeforeTheReArmRule) {
  // check 10 (late) before check 11 (re-arm): a backlog after a stall is refused as late
  LateFixture f(ClockMode::kRealtime);
  f.publish();
  ASSERT_TRUE(f.offer(f.cmd(kCtrlA, 0, 1)).accepted());
  f.now += 1.0;
  ASSERT_TRUE(f.gate.watchdog(f.view()));
  ASSERT_EQ(f.gate.rearm_from_seq(), 2);
  f.publish();
  // state 1 is both late and before the fallback: refused as late
  expect_refused(f.offer(f.cmd(kCtrlA, 1, 1)), Reason::kStale, "state_seq");
}

TEST(CommandGate, RejectsBadOptions) {
  EXPECT_THROW(CommandGate(CommandGateOptions{0, false, kTimeout, ClockMode::kRealtime, 64}),
               std::invalid_argument);
  EXPECT_THROW(CommandGate(CommandGateOptions{2, false, 0.0, ClockMode::kRealtime, 64}),
               std::invalid_argument);
  EXPECT_THROW(CommandGate(CommandGateOptions{2, false, std::nan(""), ClockMode::kRealtime, 64}),
               std::invalid_argument);
  EXPECT_THROW(CommandGate(CommandGateOptions{2, false, kTimeout, ClockMode::kRealtime, 64, -0.02}),
               std::invalid_argument);
  EXPECT_THROW(
      CommandGate(CommandGateOptions{2, false, kTimeout, ClockMode::kRealtime, 64, std::nan("")}),
      std::invalid_argument);
  for (const std::int64_t jump : {std::int64_t{0}, std::int64_t{-5}}) {
    try {
      CommandGate(CommandGateOptions{2, false, kTimeout, ClockMode::kRealtime, 64, 0.0, jump});
      ADD_FAILURE() << "max_seq_jump " << jump << " was taken";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("max_seq_jump"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace arm::plant
