// The sequence numbers of one live stream (the controller's ARM_STATE from its plant session; the
// plant's ARM_COMMAND from each controller session, plant/node/command_gate.hpp), judged so that
// one message cannot lock the receiver out. SenderSeqMemory's rule alone ("a
// seq not above the newest is older") lets a single unsigned message carrying the sender's
// session and a seq far ahead make every genuine message after it "older", for good.
//
// Rules, in this order, for a message (sender, seq, nonce) arriving at wall time now:
//   1  no stream yet, another sender (a new session), or   kFirst        accepted; the stream
//      a restart of this one: another nonce (the start's                 starts here
//      arm_state_t.session_nonce) and a seq not above the
//      newest (a restart counts from 0 again)
//   2  seq equal to the newest                              kRepeat       not accepted (the caller
//                                                                         answers a re-send)
//   3  seq below the newest                                 kOlder        refused (late, reordered
//                                                                         or replayed) ...
//      ... unless the newest has been silent for `timeout` and this message continues a track of
//      at least kResyncTrack older messages each at or at most max_jump above the one before
//      (the genuine stream, refused since a forged jump was taken): kResync, accepted, and the
//      stream continues from here
//   4  seq more than max_jump above the newest while the stream is live (its newest accepted
//      less than `timeout` ago)                             kSuspectJump  refused, remembered as
//                                                                         the candidate ...
//      ... unless it is above the candidate by at most max_jump (a follow-up confirms it: a real
//      jump, e.g. after a cut shorter than the timeout): kConfirmedJump, accepted
//   5  otherwise (seq above the newest)                     kNext         accepted
// Rules 2 to 5 judge the seq whatever the nonce (a message with another nonce and a seq above
// the newest is no restart: a forger who does not know the nonce gains nothing by changing it);
// accepting takes the message's nonce. Accepting clears the candidate and the older track. A jump
// after the stream went silent for `timeout` is not suspect (a cut). So one forged message costs
// the genuine stream nothing, and two or more consecutive forged ones (or an accepted forged jump)
// cost it at most `timeout` after the last of them. A restart is a new session at once (rule 1): a
// plant restarted with its fixed sender id is followed from its first state, not refused as "older"
// until the earlier start has been silent for `timeout`. (Unsigned, a forged message with another
// nonce and a low seq is taken as a restart, as one with another sender id always was a new
// session; the genuine sender's next message, above it, is taken by rule 5, or by rule 4 once the
// one after it follows, so neither locks the stream out.) Pure (no bus, no clock): `now` is the
// caller's monotonic wall time.
#pragma once

#include <cstdint>

namespace arm::messages {

struct LiveSequenceOptions {
  /// [-] a seq more than this above the newest of a live stream is suspect (rule 4); >= 1
  std::int64_t max_jump = 1000;
  /// [s] the stream is live while its newest accepted message is younger; also how long a
  /// forged jump can hold the genuine stream off before rule 3 re-synchronises; > 0
  double timeout = 0.1;
};

enum class SeqVerdict {
  kFirst,          ///< accepted: the first message, or a new sender session
  kNext,           ///< accepted: above the newest
  kConfirmedJump,  ///< accepted: a jump confirmed by a follow-up of the candidate
  kResync,         ///< accepted: older than the newest, but the newest went silent (rule 3)
  kRepeat,         ///< not accepted: the newest again (a re-send)
  kOlder,          ///< refused: below the newest
  kSuspectJump,    ///< refused: far above the newest of a live stream, not yet confirmed
};

/// "kNext" etc., for logs and test messages.
const char* seq_verdict_name(SeqVerdict v);

class LiveSequence {
 public:
  /// Older messages the re-sync of rule 3 needs in its track, this one included.
  static constexpr int kResyncTrack = 3;

  /// Throws std::invalid_argument for max_jump < 1 or a timeout that is not a positive number.
  explicit LiveSequence(const LiveSequenceOptions& options);

  /// Judges one message and, if it is accepted, makes it the newest. `nonce` tells apart two
  /// starts of a sender with the same fixed id (the plant's session_nonce); 0 where there is none.
  SeqVerdict offer(std::int64_t sender, std::int64_t seq, double now, std::int64_t nonce = 0);

  [[nodiscard]] static bool accepted(SeqVerdict v) {
    return v == SeqVerdict::kFirst || v == SeqVerdict::kNext || v == SeqVerdict::kConfirmedJump ||
           v == SeqVerdict::kResync;
  }

  [[nodiscard]] bool has_stream() const { return has_stream_; }
  [[nodiscard]] std::int64_t sender() const { return sender_; }
  [[nodiscard]] std::int64_t nonce() const { return nonce_; }
  [[nodiscard]] std::int64_t newest() const { return newest_; }
  /// The suspect seq waiting for a follow-up; -1 if none.
  [[nodiscard]] std::int64_t candidate() const { return has_candidate_ ? candidate_ : -1; }
  [[nodiscard]] const LiveSequenceOptions& options() const { return options_; }

 private:
  void accept(std::int64_t seq, double now, std::int64_t nonce);

  LiveSequenceOptions options_;
  std::int64_t sender_ = 0;
  std::int64_t nonce_ = 0;
  std::int64_t newest_ = -1;
  double newest_time_ = 0.0;
  std::int64_t candidate_ = 0;
  std::int64_t older_seq_ = 0;  // the newest message of the older track
  int older_count_ = 0;         // messages in the older track
  bool has_stream_ = false;
  bool has_candidate_ = false;
};

}  // namespace arm::messages
