#include "arm/messages/live_sequence.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace arm::messages {

namespace {

// hi - lo <= d for hi >= lo, exact for any int64 values (the difference of two wire values may
// not fit an int64; in uint64 it does).
bool above_by_at_most(std::int64_t hi, std::int64_t lo, std::int64_t d) {
  return static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo) <=
         static_cast<std::uint64_t>(d);
}

}  // namespace

const char* seq_verdict_name(SeqVerdict v) {
  switch (v) {
    case SeqVerdict::kFirst:
      return "kFirst";
    case SeqVerdict::kNext:
      return "kNext";
    case SeqVerdict::kConfirmedJump:
      return "kConfirmedJump";
    case SeqVerdict::kResync:
      return "kResync";
    case SeqVerdict::kRepeat:
      return "kRepeat";
    case SeqVerdict::kOlder:
      return "kOlder";
    case SeqVerdict::kSuspectJump:
      return "kSuspectJump";
  }
  return "k?";
}

LiveSequence::LiveSequence(const LiveSequenceOptions& options) : options_(options) {
  if (options_.max_jump < 1) throw std::invalid_argument("LiveSequence: max_jump must be >= 1");
  if (!(options_.timeout > 0.0) || !std::isfinite(options_.timeout)) {
    throw std::invalid_argument("LiveSequence: timeout must be a positive number of seconds");
  }
}

void LiveSequence::accept(std::int64_t seq, double now, std::int64_t nonce) {
  nonce_ = nonce;
  newest_ = seq;
  newest_time_ = now;
  has_candidate_ = false;
  older_count_ = 0;
}

SeqVerdict LiveSequence::offer(std::int64_t sender, std::int64_t seq, double now,
                               std::int64_t nonce) {
  // 1: a new stream: another sender, or a restart of this one (another nonce, and a seq that
  // counts again from below the newest)
  if (!has_stream_ || sender != sender_ || (nonce != nonce_ && seq <= newest_)) {
    has_stream_ = true;
    sender_ = sender;
    accept(seq, now, nonce);
    return SeqVerdict::kFirst;
  }
  // 2: a repeat
  if (seq == newest_) return SeqVerdict::kRepeat;
  const bool live = now - newest_time_ < options_.timeout;
  // 3: older; a track of older messages outlasting a silent newest re-synchronises
  if (seq < newest_) {
    const bool continues = older_count_ > 0 && seq >= older_seq_ &&
                           above_by_at_most(seq, older_seq_, options_.max_jump);
    older_count_ = continues ? older_count_ + 1 : 1;
    older_seq_ = seq;
    if (!live && older_count_ >= kResyncTrack) {
      accept(seq, now, nonce);
      return SeqVerdict::kResync;
    }
    return SeqVerdict::kOlder;
  }
  // 4: a jump far ahead of a live stream (seq > newest_ here)
  if (live && !above_by_at_most(seq, newest_, options_.max_jump)) {
    if (has_candidate_ && seq > candidate_ &&
        above_by_at_most(seq, candidate_, options_.max_jump)) {
      accept(seq, now, nonce);
      return SeqVerdict::kConfirmedJump;
    }
    has_candidate_ = true;
    candidate_ = seq;
    return SeqVerdict::kSuspectJump;
  }
  // 5
  accept(seq, now, nonce);
  return SeqVerdict::kNext;
}

}  // namespace arm::messages
