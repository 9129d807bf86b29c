// Sequences, not packets: the input is a script of a genuine stream and an adversary on the same
// bus, and the harness checks what the acceptance rules promise over time (a violation aborts,
// so libFuzzer reports it as a crash). Two parts, chosen by the first byte:
//
//   states (the controller's LiveSequence, messages/include/arm/messages/live_sequence.hpp): a
//     genuine plant session publishes at 1 kHz, now and then losing a few states, falling
//     silent or restarting with its fixed sender id (a new session_nonce, seqs from 0); the
//     adversary sends unsigned states with the plant's session and nonce and any seq (far ahead,
//     just ahead, replayed), or another session's or nonce's. Promises: one forged state far
//     ahead of the live stream is not taken; refused adversary messages cost the genuine stream
//     nothing; a genuine state that arrives a timeout after the adversary's last message,
//     kResyncTrack genuine states later, is accepted (no forged or replayed state locks the
//     controller out for longer); and the first state of a restarted plant is taken.
//   commands (the plant's CommandGate, plant/node/command_gate.hpp): a genuine controller
//     answers every state promptly; the adversary replays any command recorded so far, of this
//     controller session or of an earlier one; sessions change (a controller restart), the plant
//     resets or restarts with the same session id (a new start nonce), time passes without
//     commands. On a signed bus (with --auth-key a forged command never reaches the gate) that is
//     all; on an unsigned one (chosen by the first byte) the adversary also forges copies of the
//     newest genuine command with the controller's session and a seq far ahead (one, or
//     consecutive ones), just ahead or any, answering a new state before the genuine controller
//     does. Promises: a replay is never applied (unsigned: unless a forged command was taken
//     since the last genuine one), one forged command far ahead of a live stream is not taken,
//     and a genuine answer to the newest state is applied whenever the rules say so (the plant
//     is not in a fallback waiting for a later state, and no other session holds it), on an
//     unsigned bus once no forged command was taken since the last genuine one, or the
//     adversary has been silent for the watchdog timeout and kResyncTrack genuine commands.
//
// The script is read byte by byte (seq_stream_fuzz.cpp's Script); running out of bytes ends it.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <vector>

#include "arm/messages/live_sequence.hpp"
#include "command_gate.hpp"

namespace {

struct Script {
  const std::uint8_t* data;
  std::size_t size;
  std::size_t at = 0;
  [[nodiscard]] bool more() const { return at < size; }
  std::uint8_t byte() { return at < size ? data[at++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | (byte() << 8)); }
  std::int64_t i64() {
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(byte()) << (8 * k);
    std::int64_t r;
    std::memcpy(&r, &v, sizeof r);
    return r;
  }
};

[[noreturn]] void fail(const char* what, long long a, long long b) {
  std::fprintf(stderr, "seq_streams: %s (%lld, %lld)\n", what, a, b);
  std::abort();
}

// ---- states --------------------------------------------------------------------------------

void states(Script& s) {
  using arm::messages::LiveSequence;
  constexpr std::int64_t kPlant = 2001;
  constexpr double kPeriod = 1e-3, kTimeout = 0.1;
  LiveSequence seq({.max_jump = 1000, .timeout = kTimeout});
  std::int64_t genuine = 0;  // the genuine plant's newest seq
  std::int64_t nonce = 1;    // its start's session_nonce (> 0; the adversary's other ones < 0)
  bool restarted = false;    // the plant restarted; its next state is the new start's first
  std::int64_t seen = 1;     // the nonce of the newest genuine state sent (what a forger knows)
  double now = 0.0;
  double adversary_last = -1e9;     // [s] time of the adversary's last message
  int genuine_since = 0;            // genuine states since then
  bool adversary_taken = false;     // an adversary message was accepted since the last genuine one
  int adversary_since = 0;          // adversary messages since the last genuine one was accepted
  std::int64_t genuine_newest = 0;  // the newest genuine seq accepted ...
  double genuine_taken_at = -1e9;   // ... and when [s]
  auto adversary = [&](std::int64_t sender, std::int64_t sq, std::int64_t nc) {
    adversary_last = now;
    genuine_since = 0;
    const bool genuine_stream = seq.has_stream() && seq.sender() == kPlant && seq.nonce() == nonce;
    const bool ok = LiveSequence::accepted(seq.offer(sender, sq, now, nc));
    // Promise 0: the first forged message after a genuine one that jumps more than max_jump
    // ahead of the live stream is not taken (it waits for a follow-up that a forger of one
    // message does not send). (Wire seqs: compared in uint64 to avoid overflow.)
    const bool far = sq > genuine_newest &&
                     static_cast<std::uint64_t>(sq) - static_cast<std::uint64_t>(genuine_newest) >
                         static_cast<std::uint64_t>(seq.options().max_jump);
    if (adversary_since == 0 && genuine_stream && sender == kPlant && nc == nonce && far &&
        now - genuine_taken_at < kTimeout && ok)
      fail("one forged state far ahead of a live stream was taken", sq, genuine_newest);
    ++adversary_since;
    if (ok) adversary_taken = true;
  };
  while (s.more()) {
    const std::uint8_t op = s.byte();
    switch (op % 8) {
      case 0:
      case 1:
      case 2: {  // genuine states, each possibly after a few lost ones
        const int n = 1 + (op >> 3) % 8;
        for (int k = 0; k < n; ++k) {
          genuine += 1 + ((op >> 6) == 3 ? k % 3 : 0);
          now += kPeriod;
          ++genuine_since;
          seen = nonce;
          const auto v = seq.offer(kPlant, genuine, now, nonce);
          const bool ok = LiveSequence::accepted(v);
          // Promise 3: a restarted plant (same sender id, new nonce, seqs from 0 again) is
          // followed from its first state (a new session, or above the newest), unless an
          // adversary message was taken since the last genuine state.
          if (restarted && !adversary_taken && !ok)
            fail("a restarted plant's first state was refused", genuine, static_cast<long long>(v));
          restarted = false;
          // Promise 1: refused messages of the adversary (a suspect jump, a replay) cost the
          // genuine stream nothing.
          if (!adversary_taken && !ok)
            fail("a genuine state was refused though no adversary message was taken", genuine,
                 static_cast<long long>(v));
          // Promise 2: a taken one costs at most the timeout (and the few states a re-sync or a
          // confirmation needs). Except a repeat: a genuine state with the seq of a forged one
          // that was taken is answered as a re-send of it (without signed states the controller
          // cannot tell them apart); the next one is taken.
          if (now - adversary_last >= kTimeout && genuine_since >= LiveSequence::kResyncTrack &&
              !ok && v != arm::messages::SeqVerdict::kRepeat)
            fail("a genuine state was refused a timeout after the adversary's last message",
                 genuine, static_cast<long long>(v));
          if (ok) {
            adversary_taken = false;
            adversary_since = 0;
            genuine_newest = genuine;
            genuine_taken_at = now;
          }
        }
        break;
      }
      case 3:  // the genuine plant falls silent (up to 0.255 s), or restarts with its id
        now += 1e-3 * static_cast<double>(s.byte());
        if ((op & 0x80) != 0) {
          ++nonce;
          genuine = -1;  // the new start's first state is seq 0 (or a little later, if lost)
          restarted = true;
        }
        break;
      case 4:  // forged: the plant's session, any seq
        adversary(kPlant, s.i64(), seen);
        break;
      case 5: {  // forged: just ahead of the newest, consecutive copies
        const std::int64_t base = genuine + 1 + s.u16();
        const int n = 1 + s.byte() % 4;
        for (int k = 0; k < n; ++k) adversary(kPlant, base + k, seen);
        break;
      }
      case 6:  // replayed: an earlier genuine seq
        adversary(kPlant, genuine - s.u16(), seen);
        break;
      default:  // another session (a forged plant restart): another id, or the id and a nonce
        if ((op & 0x80) != 0) {
          adversary(kPlant, s.i64(), -1 - s.byte());
        } else {
          adversary(kPlant + 1 + s.byte(), s.i64(), seen);
        }
        break;
    }
  }
}

// ---- commands ------------------------------------------------------------------------------

void commands(Script& s, bool lockstep, bool unsigned_bus) {
  using namespace arm::plant;
  using arm::messages::LiveSequence;
  constexpr std::int64_t kPlant = 1000;
  constexpr std::int64_t kFar = 1'000'000'000;  // [-] a forged seq this far ahead
  constexpr double kWatchdog = 0.1, kPeriod = 1e-3;
  CommandGateOptions o;
  o.dof = 2;
  o.has_motors = false;
  o.watchdog_timeout = kWatchdog;
  o.clock = lockstep ? ClockMode::kLockstep : ClockMode::kRealtime;
  o.max_tracked_senders = 4;
  o.max_command_age = 0.02;
  CommandGate gate(o);
  const std::vector<double> values{0.5, -0.5};
  std::vector<CommandFields> recorded;  // every genuine command sent, replayable
  std::int64_t controller = 7, next_seq = 0, published = -1;
  std::int64_t nonce = 1;  // the plant start's session_nonce
  double now = 1.0;
  double holder_heard = 0.0;  // [s] when the holder's last command was applied
  // The adversary on an unsigned bus, since the genuine controller's last accepted command:
  double adversary_last = -1e9;         // [s] time of its last message (forged or replayed)
  int genuine_since = 0;                // genuine commands since then
  bool adversary_taken = false;         // one of its messages was accepted
  int adversary_since = 0;              // its messages
  std::set<std::int64_t> forged_taken;  // seqs of forged commands accepted (this controller)
  std::int64_t genuine_newest = -1;     // the newest genuine seq accepted ...
  double genuine_taken_at = -1e9;       // ... and when [s]
  auto forget_adversary = [&] {         // a new controller session or plant start
    adversary_taken = false;
    adversary_since = 0;
    forged_taken.clear();
    genuine_newest = -1;
    genuine_taken_at = -1e9;
  };
  PlantView view{kPlant, published, now, nonce};
  auto publish = [&] {  // one tick of the node's realtime loop: the watchdog, then the state
    now += kPeriod;
    view = {kPlant, published, now, nonce};
    (void)gate.watchdog(view);  // a trip now: the state published next shows the fallback
    ++published;
    view = {kPlant, published, now, nonce};
    gate.published(published, now);
  };
  auto answer = [&] {  // the genuine controller answers the newest state
    CommandFields f;
    f.sender_id = controller;
    f.seq = next_seq++;
    f.state_seq = published;
    f.state_sender_id = kPlant;
    f.state_nonce = nonce;
    f.armed = true;
    f.mode = kModeTorque;
    f.values = values;
    ++genuine_since;
    // The rules must take it unless another session holds the plant and has not been silent
    // for the watchdog timeout (check 9); it answers the newest state, so a fallback (check 11)
    // never stops it. On an unsigned bus, also unless a forged command was taken since the last
    // genuine one; then at the latest once the adversary has been silent for the watchdog
    // timeout and kResyncTrack genuine commands (LiveSequence rule 3), except the genuine
    // command with the seq of a forged one taken (a re-send of it, for the gate).
    const bool held_by_other =
        gate.holder() != 0 && gate.holder() != controller && now - holder_heard < kWatchdog;
    const bool resynced = now - adversary_last >= kWatchdog &&
                          genuine_since >= LiveSequence::kResyncTrack &&
                          forged_taken.count(f.seq) == 0;
    const Decision d = gate.offer(f, view);
    if (!held_by_other && (!adversary_taken || resynced) && !d.accepted())
      fail("a prompt genuine command was refused", f.seq, static_cast<long long>(d.reason));
    if (d.accepted()) {
      holder_heard = now;
      adversary_taken = false;
      adversary_since = 0;
      genuine_newest = f.seq;
      genuine_taken_at = now;
    }
    if (recorded.size() < 4096) recorded.push_back(f);
  };
  auto genuine = [&] {
    publish();
    answer();
  };
  auto adversary = [&](const CommandFields& c, bool replay) {
    adversary_last = now;
    genuine_since = 0;
    const std::int64_t held = gate.command_seq(), held_sender = gate.command_sender();
    const Decision d = gate.offer(c, view);
    if (replay && !adversary_taken) {
      if (d.accepted())
        fail("a replayed command was applied", c.seq, static_cast<long long>(c.sender_id));
      if (gate.command_seq() != held || gate.command_sender() != held_sender)
        fail("a replay changed the held command", c.seq, held);
    }
    // Promise: the first forged command after a genuine one taken less than the watchdog
    // timeout ago, with that session and a seq more than max_seq_jump above it, is not taken.
    // (Wire seqs: compared in uint64 to avoid overflow.)
    const bool far =
        c.sender_id == controller && genuine_newest >= 0 && c.seq > genuine_newest &&
        static_cast<std::uint64_t>(c.seq) - static_cast<std::uint64_t>(genuine_newest) >
            static_cast<std::uint64_t>(o.max_seq_jump);
    if (!replay && adversary_since == 0 && far && now - genuine_taken_at < kWatchdog &&
        d.accepted())
      fail("one forged command far ahead of a live session was taken", c.seq, genuine_newest);
    ++adversary_since;
    if (d.accepted()) {
      adversary_taken = true;
      if (!replay && c.sender_id == controller) forged_taken.insert(c.seq);
    }
  };
  while (s.more()) {
    const std::uint8_t op = s.byte();
    switch (op % 6) {
      case 0:
      case 1: {
        const int n = 1 + (op >> 3) % 8;
        for (int k = 0; k < n; ++k) genuine();
        break;
      }
      case 2: {
        if (recorded.empty()) break;
        if (!unsigned_bus || (op & 0x80) == 0) {  // a replay of any recorded command (any session)
          adversary(recorded[s.u16() % recorded.size()], /*replay=*/true);
          break;
        }
        // Unsigned: a new state, which the forger answers first with a copy of the newest
        // genuine command (the controller's session) and another seq; then the genuine answer.
        publish();
        CommandFields f = recorded.back();
        f.sender_id = controller;
        f.state_seq = published;
        f.state_nonce = nonce;
        const std::int64_t newest = next_seq - 1;
        const std::uint8_t kind = s.byte();
        switch (kind % 4) {
          case 0:  // one, far ahead
            f.seq = newest + kFar + s.u16();
            adversary(f, false);
            break;
          case 1: {  // consecutive, far ahead (the second confirms the jump)
            const std::int64_t base = newest + kFar + s.u16();
            for (int k = 0, n = 1 + s.byte() % 4; k < n; ++k) {
              f.seq = base + k;
              adversary(f, false);
            }
            break;
          }
          case 2:  // just ahead
            f.seq = newest + 1 + s.u16() % 1000;
            adversary(f, false);
            break;
          default:  // any
            f.seq = s.i64();
            adversary(f, false);
            break;
        }
        answer();
        break;
      }
      case 3:  // time passes without commands (the plant keeps publishing in realtime)
        for (int k = 0, n = s.byte(); k < n; ++k) publish();
        break;
      case 4:  // the controller restarts: a new session from seq 0, after the old one's silence
        ++controller;
        next_seq = 0;
        forget_adversary();
        for (int k = 0, n = static_cast<int>(kWatchdog / kPeriod) + 2 + s.byte(); k < n; ++k)
          publish();
        break;
      default:
        if ((op & 0x80) != 0) {  // the plant restarts with the same fixed sender_id
          gate = CommandGate(o);
          ++nonce;
          published = -1;
          holder_heard = 0.0;
          forget_adversary();
          view = {kPlant, published, now, nonce};
        } else {  // a reset or set-state of the plant
          gate.reset(view);
        }
        break;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Script s{data, size};
  const std::uint8_t part = s.byte();
  if (part % 3 == 0) {
    states(s);
  } else {
    commands(s, part % 3 == 2, (part / 3) % 2 == 1);  // (unsigned: a forger on the bus)
  }
  return 0;
}
