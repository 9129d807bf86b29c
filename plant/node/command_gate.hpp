// The plant's acceptance rules for actuation commands, as a pure class: no bus, no clock, no
// threads. The arm-plant node decodes an arm_command_t, copies the fields below into a
// CommandFields, tells the gate where the plant is (PlantView) and applies what the gate accepts.
//
// After Drake's iiwa driver (a command must name the status it answers and the driver's session)
// and libfranka (a command stream that stops or goes bad puts the robot into a safe reflex that
// only an explicit recovery leaves).
//
// Checks, in this order (the first that fails is the reason):
//   1  sender_id <= 0 or seq < 0                          REASON_OUT_OF_RANGE   (4)
//   2  value count != the plant's joint count             REASON_SIZE_MISMATCH  (2)
//   3  mode not MODE_TORQUE (1) / MODE_VOLTAGE (2)        REASON_UNKNOWN_CODE   (5)
//   4  armed and a value NaN or infinite                  REASON_NOT_FINITE     (3)
//      (an unarmed command's values are not used, so they may be NaN)
//   5  MODE_VOLTAGE while the plant has no motor layer    REASON_NOT_ALLOWED    (10)
//   6  start guard: the plant has published no state yet  REASON_NOT_ALLOWED    (10)
//   7  state_sender_id is not this plant's session, or    REASON_FOREIGN_SESSION (8)
//      state_nonce is not this plant start's nonce (a command for an earlier start of a plant
//      with the same fixed sender_id, e.g. replayed from a log)
//   8  the sender's seq stream (messages::LiveSequence per controller session, timeout =
//      watchdog_timeout, max_jump = max_seq_jump):
//      seq not above the last seq accepted from this sender REASON_STALE        (7)
//      (exception: the same seq answering the same state again is a lockstep re-send: ignored,
//       neither applied nor counted as a refusal)
//      seq more than max_seq_jump above the last accepted from a live sender (one accepted
//      less than watchdog_timeout ago), not yet confirmed by a follow-up
//                                                         REASON_OUT_OF_RANGE   (4)
//      (exception: below the last accepted, after it has been silent for watchdog_timeout, the
//       third of a track of older commands that answers a newer state than the last accepted
//       did re-synchronises: the genuine stream below a forged jump, LiveSequence rule 3)
//   9  another controller session holds the plant and has not been silent for the watchdog
//      timeout                                            REASON_FOREIGN_SESSION (8)
//  10  lockstep: state_seq is not the pending state, or that state was already answered
//                                                         REASON_STALE          (7)
//      realtime: state_seq < 0                            REASON_OUT_OF_RANGE   (4)
//                state_seq above the newest state published REASON_INCONSISTENT (9)
//                the state it answers was published more than max_command_age ago (a late
//                command; with max_command_age > 0)      REASON_STALE          (7)
//  11  re-arm rule: armed, the fallback is in force, and state_seq is below the first state
//      published after the fallback engaged               REASON_NOT_ALLOWED    (10)
//
// Session hold: the first accepted armed command makes its sender the holder. A command from
// any other session is refused (9) until the holder has been silent for watchdog_timeout (wall
// time, both clocks); "silent" means it sent no command that passed checks 1-8 (one that passed
// check 8 as a re-sync counts only if it is accepted). Then an armed
// command from the new session takes over; in realtime only through the fallback, which the
// holder's silence has tripped, and a re-arm (11). offer() runs the watchdog before its checks,
// so this holds also for a command that arrives in the tick the silence reaches the timeout.
//
// Late commands (realtime, max_command_age > 0): the node tells the gate when it publishes each
// state (published()); a command answering a state published more than max_command_age before
// the command is offered is refused (10), after Drake's iiwa driver, which holds its position
// when commands stop being fresh. Being refused, late commands do not feed the watchdog: when
// every command arrives late, it trips and the fallback holds the arm (and re-arming needs a
// command that is not late). The holder still counts as heard (check 9 comes first): a late
// controller keeps its session. In lockstep the plant waits for the answer, so age does not
// apply.
//
// Forged seqs (check 8): without --auth-key anyone on the bus can send a command with the
// holder's session id. A seq not above the newest accepted was enough to lock a session out: one
// forged command with seq + 10^9, once accepted, made every genuine command after it "older"
// for good. Now such a jump of a live sender is refused unless the next command follows it
// (LiveSequence rule 4), so one forged command costs the genuine stream nothing; forged commands
// that confirm their jump are accepted (unsigned, they cannot be told from genuine ones), and
// then the genuine stream is taken again once the forged one has been silent for
// watchdog_timeout (rule 3: a track of kResyncTrack older commands re-synchronises), through the
// fallback that silence trips and a re-arm. Commands older than the newest are refused as before:
// a re-sync must also answer a newer state than the newest accepted command did, which late,
// reordered and replayed commands do not, so they are never applied. (After an accepted forged
// jump the genuine commands refused below it can be replayed, and one of those may be the one
// that re-synchronises; with max_command_age it is refused if late.) A plant restart makes a new
// gate, with no memory of seqs.
//
// Fallback: in force at start and after a reset/set-state (no command yet), after an accepted
// unarmed command (disarm), and in realtime when no command was accepted for watchdog_timeout
// (a watchdog trip). The node then applies arm::plant::fallback_torque about the position where
// the fallback engaged. Re-arm: an armed command leaves the fallback only if its state_seq is at
// least rearm_from_seq(), the seq of the first state published after the fallback engaged, i.e.
// the controller has seen a state showing ARM_FLAG_WATCHDOG_FALLBACK and still chose to arm.
#pragma once

#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <utility>

#include "arm/messages/live_sequence.hpp"
#include "arm/messages/sender_memory.hpp"

namespace arm::plant {

/// Refusal reasons; the numbers equal refusal_t's REASON_* constants.
enum class Reason : int {
  kNone = 0,
  kDecodeFailed = 1,
  kSizeMismatch = 2,
  kNotFinite = 3,
  kOutOfRange = 4,
  kUnknownCode = 5,
  kUnknownName = 6,
  kStale = 7,
  kForeignSession = 8,
  kInconsistent = 9,
  kNotAllowed = 10,
  kUnauthenticated = 11,  ///< checked by the node before the gate (message_auth.hpp)
};

/// "REASON_STALE" etc., for logs.
const char* reason_name(Reason reason);

enum class ClockMode { kRealtime, kLockstep };

/// Command modes; the numbers equal arm_command_t's MODE_* constants.
inline constexpr int kModeTorque = 1;
inline constexpr int kModeVoltage = 2;

struct CommandGateOptions {
  int dof = 0;                    ///< joints of the plant
  bool has_motors = false;        ///< motor layer on (voltage commands allowed)
  double watchdog_timeout = 0.1;  ///< [s] wall time; > 0
  ClockMode clock = ClockMode::kRealtime;
  /// sessions whose seq stream is remembered for check 8 (messages::SenderMemory: the least
  /// recently accepted one is forgotten first)
  std::size_t max_tracked_senders = 64;
  /// [s] realtime: a command answering a state published more than this before it is offered
  /// is refused as late (check 10); 0 = no limit. Needs published() for every state.
  double max_command_age = 0.0;
  /// [-] check 8: a seq more than this above the last accepted from a live sender waits for a
  /// follow-up (messages::LiveSequence rule 4); >= 1
  std::int64_t max_seq_jump = 1000;
};

/// The fields of one arm_command_t the gate looks at.
struct CommandFields {
  std::int64_t sender_id = 0;
  std::int64_t seq = -1;
  std::int64_t state_seq = -1;
  std::int64_t state_sender_id = 0;
  std::int64_t state_nonce = 0;
  bool armed = false;
  int mode = 0;
  std::span<const double> values;
};

/// Where the plant is when a command arrives or the watchdog is asked.
struct PlantView {
  std::int64_t session = 0;  ///< this plant's sender_id
  std::int64_t published_seq =
      -1;                  ///< seq of the newest arm_state_t published; -1 before the first
  double now = 0.0;        ///< [s] monotonic wall clock
  std::int64_t nonce = 0;  ///< this plant start's arm_state_t.session_nonce (check 7)
};

enum class Verdict {
  kAccepted,          ///< apply it (armed: its values; unarmed: the fallback)
  kIgnoredDuplicate,  ///< a lockstep re-send of a command already accepted: drop silently
  kRefused,           ///< do not apply; count and announce on <prefix>/REFUSAL
};

struct Decision {
  Verdict verdict = Verdict::kRefused;
  Reason reason = Reason::kNone;
  std::string field;  ///< offending field ("value[3]", "state_seq"); "" for the whole message
  std::string text;   ///< expected vs received, and what to do
  bool engaged_fallback = false;  ///< this (unarmed) command put the plant into its fallback
  bool rearmed = false;           ///< this (armed) command ended the fallback
  [[nodiscard]] bool accepted() const { return verdict == Verdict::kAccepted; }
};

enum class FallbackCause {
  kNone,       ///< not in fallback: the holder's armed command is applied
  kNoCommand,  ///< since start or the last reset/set-state no command was accepted
  kWatchdog,   ///< realtime: no accepted command for watchdog_timeout
  kDisarmed,   ///< the controller sent armed = false
};

class CommandGate {
 public:
  explicit CommandGate(const CommandGateOptions& options);

  /// Judges one command. An accepted command becomes the held command.
  Decision offer(const CommandFields& cmd, const PlantView& view);

  /// The node published state `seq` (each new one, in order) at `now` [s], the clock of
  /// PlantView::now. Used by the late-command rule (max_command_age > 0); otherwise a no-op.
  void published(std::int64_t seq, double now);

  /// Realtime watchdog; call every loop. Returns true when it tripped now (fallback engaged).
  /// Does nothing in lockstep: there the plant does not step without an answer.
  bool watchdog(const PlantView& view);

  /// The plant's physical state was reset or set: fallback (kNoCommand), held command dropped.
  /// Sender seq memory and the session holder stay.
  void reset(const PlantView& view);

  [[nodiscard]] bool in_fallback() const { return cause_ != FallbackCause::kNone; }
  [[nodiscard]] FallbackCause fallback_cause() const { return cause_; }
  /// An armed command must answer a state with seq >= this to leave the fallback.
  [[nodiscard]] std::int64_t rearm_from_seq() const { return rearm_from_; }
  /// +1 every time the fallback engages (start counts as 1); the node captures its hold
  /// position when this changes.
  [[nodiscard]] std::uint64_t fallback_epoch() const { return epoch_; }

  /// The held (last accepted) command since start or reset.
  [[nodiscard]] bool has_command() const { return has_command_; }
  [[nodiscard]] std::int64_t command_seq() const { return has_command_ ? held_seq_ : -1; }
  [[nodiscard]] std::int64_t command_sender() const { return has_command_ ? held_sender_ : 0; }
  [[nodiscard]] bool command_armed() const { return has_command_ && held_armed_; }
  [[nodiscard]] int command_mode() const { return has_command_ ? held_mode_ : 0; }

  /// Session in control (sender of the first accepted armed command); 0 if none yet.
  [[nodiscard]] std::int64_t holder() const { return holder_; }

  [[nodiscard]] std::int64_t num_accepted() const { return accepted_; }
  [[nodiscard]] std::int64_t num_refused() const { return refused_; }
  [[nodiscard]] std::int64_t num_duplicates() const { return duplicates_; }
  [[nodiscard]] std::int64_t num_watchdog_trips() const { return trips_; }
  /// Commands refused as a suspect seq jump (check 8, REASON_OUT_OF_RANGE on seq).
  [[nodiscard]] std::int64_t num_seq_jumps_refused() const { return jumps_refused_; }
  /// Sessions taken again below a forged jump (check 8, messages::SeqVerdict::kResync).
  [[nodiscard]] std::int64_t num_seq_resyncs() const { return resyncs_; }
  [[nodiscard]] const CommandGateOptions& options() const { return options_; }

 private:
  Decision refuse(Reason reason, std::string field, std::string text);
  void engage(FallbackCause cause, const PlantView& view);

  CommandGateOptions options_;
  FallbackCause cause_ = FallbackCause::kNoCommand;
  std::int64_t rearm_from_ = 0;
  std::uint64_t epoch_ = 1;

  bool has_command_ = false;
  std::int64_t held_seq_ = -1, held_sender_ = 0;
  bool held_armed_ = false;
  int held_mode_ = 0;
  double last_accept_time_ = 0.0;

  std::int64_t holder_ = 0;
  double holder_heard_ = 0.0;
  std::int64_t answered_state_ = -1;  // lockstep: state already answered
  // late-command rule: (seq, publication time) of the states published in the last
  // max_command_age, oldest first
  std::deque<std::pair<std::int64_t, double>> recent_states_;
  void forget_states_before(double t);

  // check 8: each sender's seq stream, with the state_seq its newest accepted command answered
  // (to tell a lockstep re-send)
  struct SenderStream {
    messages::LiveSequence seqs;
    std::int64_t answered = -1;
  };
  messages::LiveSequence fresh_;  // a new sender's stream, before its first command
  messages::SenderMemory<SenderStream> senders_;

  std::int64_t accepted_ = 0, refused_ = 0, duplicates_ = 0, trips_ = 0;
  std::int64_t jumps_refused_ = 0, resyncs_ = 0;
};

}  // namespace arm::plant
