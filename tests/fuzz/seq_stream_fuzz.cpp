// Sequences, not packets: the input is a script of a genuine stream and an adversary on the same
// bus, and the harness checks what the acceptance rules promise over time (a violation aborts,
// so libFuzzer reports it as a crash). Two parts, chosen by the first byte:
//
//   states (the controller's LiveSequence, messages/include/arm/messages/live_sequence.hpp): a
//     genuine plant session publishes at 1 kHz, now and then losing a few states or falling
//     silent; the adversary sends unsigned states with the plant's session and any seq (far
//     ahead, just ahead, replayed), or another session's. Promises: one forged state far ahead
//     of the live stream is not taken; refused adversary messages cost the genuine stream
//     nothing; and a genuine state that arrives a timeout after the adversary's last message,
//     kResyncTrack genuine states later, is accepted (no forged or replayed state locks the
//     controller out for longer).
//   commands (the plant's CommandGate, plant/node/command_gate.hpp), as on a signed bus (with
//     --auth-key a forged command never reaches the gate): a genuine controller answers every
//     state promptly; the adversary replays any command recorded so far, of this controller
//     session or of an earlier one; sessions change (a controller restart), the plant resets or
//     restarts with the same session id (a new start nonce), time passes without commands.
//     Promises: a replay is never applied, and a genuine answer to
//     the newest state is applied whenever the rules say so (the plant is not in a fallback
//     waiting for a later state, and no other session holds it).
//
// The script is read byte by byte (seq_stream_fuzz.cpp's Script); running out of bytes ends it.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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
  double now = 0.0;
  double adversary_last = -1e9;     // [s] time of the adversary's last message
  int genuine_since = 0;            // genuine states since then
  bool adversary_taken = false;     // an adversary message was accepted since the last genuine one
  int adversary_since = 0;          // adversary messages since the last genuine one was accepted
  std::int64_t genuine_newest = 0;  // the newest genuine seq accepted ...
  double genuine_taken_at = -1e9;   // ... and when [s]
  auto adversary = [&](std::int64_t sender, std::int64_t sq) {
    adversary_last = now;
    genuine_since = 0;
    const bool ok = LiveSequence::accepted(seq.offer(sender, sq, now));
    // Promise 0: the first forged message after a genuine one that jumps more than max_jump
    // ahead of the live stream is not taken (it waits for a follow-up that a forger of one
    // message does not send). (Wire seqs: compared in uint64 to avoid overflow.)
    const bool far = sq > genuine_newest &&
                     static_cast<std::uint64_t>(sq) - static_cast<std::uint64_t>(genuine_newest) >
                         static_cast<std::uint64_t>(seq.options().max_jump);
    if (adversary_since == 0 && sender == kPlant && far && now - genuine_taken_at < kTimeout && ok)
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
          const auto v = seq.offer(kPlant, genuine, now);
          const bool ok = LiveSequence::accepted(v);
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
      case 3:  // the genuine plant falls silent (up to 0.255 s)
        now += 1e-3 * static_cast<double>(s.byte());
        break;
      case 4:  // forged: the plant's session, any seq
        adversary(kPlant, s.i64());
        break;
      case 5: {  // forged: just ahead of the newest, consecutive copies
        const std::int64_t base = genuine + 1 + s.u16();
        const int n = 1 + s.byte() % 4;
        for (int k = 0; k < n; ++k) adversary(kPlant, base + k);
        break;
      }
      case 6:  // replayed: an earlier genuine seq
        adversary(kPlant, genuine - s.u16());
        break;
      default:  // another session (a forged plant restart)
        adversary(kPlant + 1 + s.byte(), s.i64());
        break;
    }
  }
}

// ---- commands ------------------------------------------------------------------------------

void commands(Script& s, bool lockstep) {
  using namespace arm::plant;
  constexpr std::int64_t kPlant = 1000;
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
  PlantView view{kPlant, published, now, nonce};
  auto publish = [&] {  // one tick of the node's realtime loop: the watchdog, then the state
    now += kPeriod;
    view = {kPlant, published, now, nonce};
    (void)gate.watchdog(view);  // a trip now: the state published next shows the fallback
    ++published;
    view = {kPlant, published, now, nonce};
    gate.published(published, now);
  };
  auto genuine = [&] {
    publish();
    CommandFields f;
    f.sender_id = controller;
    f.seq = next_seq++;
    f.state_seq = published;
    f.state_sender_id = kPlant;
    f.state_nonce = nonce;
    f.armed = true;
    f.mode = kModeTorque;
    f.values = values;
    // The rules must take it unless another session holds the plant and has not been silent
    // for the watchdog timeout (check 9); it answers the newest state, so a fallback (check 11)
    // never stops it.
    const bool held_by_other =
        gate.holder() != 0 && gate.holder() != controller && now - holder_heard < kWatchdog;
    const Decision d = gate.offer(f, view);
    if (!held_by_other && !d.accepted())
      fail("a prompt genuine command was refused", f.seq, static_cast<long long>(d.reason));
    if (d.accepted()) holder_heard = now;
    if (recorded.size() < 4096) recorded.push_back(f);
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
      case 2: {  // a replay of any recorded command (any session)
        if (recorded.empty()) break;
        const CommandFields& r = recorded[s.u16() % recorded.size()];
        const std::int64_t held = gate.command_seq(), held_sender = gate.command_sender();
        const Decision d = gate.offer(r, view);
        if (d.accepted())
          fail("a replayed command was applied", r.seq, static_cast<long long>(r.sender_id));
        if (gate.command_seq() != held || gate.command_sender() != held_sender)
          fail("a replay changed the held command", r.seq, held);
        break;
      }
      case 3:  // time passes without commands (the plant keeps publishing in realtime)
        for (int k = 0, n = s.byte(); k < n; ++k) publish();
        break;
      case 4:  // the controller restarts: a new session from seq 0, after the old one's silence
        ++controller;
        next_seq = 0;
        for (int k = 0, n = static_cast<int>(kWatchdog / kPeriod) + 2 + s.byte(); k < n; ++k)
          publish();
        break;
      default:
        if ((op & 0x80) != 0) {  // the plant restarts with the same fixed sender_id
          gate = CommandGate(o);
          ++nonce;
          published = -1;
          holder_heard = 0.0;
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
    commands(s, part % 3 == 2);
  }
  return 0;
}
