#include "command_gate.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <utility>

namespace arm::plant {

const char* reason_name(Reason reason) {
  switch (reason) {
    case Reason::kNone:
      return "REASON_NONE";
    case Reason::kDecodeFailed:
      return "REASON_DECODE_FAILED";
    case Reason::kSizeMismatch:
      return "REASON_SIZE_MISMATCH";
    case Reason::kNotFinite:
      return "REASON_NOT_FINITE";
    case Reason::kOutOfRange:
      return "REASON_OUT_OF_RANGE";
    case Reason::kUnknownCode:
      return "REASON_UNKNOWN_CODE";
    case Reason::kUnknownName:
      return "REASON_UNKNOWN_NAME";
    case Reason::kStale:
      return "REASON_STALE";
    case Reason::kForeignSession:
      return "REASON_FOREIGN_SESSION";
    case Reason::kInconsistent:
      return "REASON_INCONSISTENT";
    case Reason::kNotAllowed:
      return "REASON_NOT_ALLOWED";
    case Reason::kUnauthenticated:
      return "REASON_UNAUTHENTICATED";
  }
  return "REASON_?";
}

namespace {

// Checks the options; the seq rules of check 8 (a live sender is one heard within the watchdog
// timeout, which also bounds how long a forged jump holds the genuine stream off).
messages::LiveSequenceOptions checked_seq_options(const CommandGateOptions& o) {
  if (o.dof <= 0) throw std::invalid_argument("CommandGate: dof must be > 0");
  if (!(o.watchdog_timeout > 0.0) || !std::isfinite(o.watchdog_timeout)) {
    throw std::invalid_argument(
        "CommandGate: watchdog_timeout must be a positive number of seconds");
  }
  if (!(o.max_command_age >= 0.0) || !std::isfinite(o.max_command_age)) {
    throw std::invalid_argument(
        "CommandGate: max_command_age must be a number of seconds >= 0 (0 = no limit)");
  }
  if (o.max_seq_jump < 1) {
    throw std::invalid_argument(fmt::format(
        "CommandGate: max_seq_jump must be >= 1 (command seqs), got {}", o.max_seq_jump));
  }
  return {.max_jump = o.max_seq_jump, .timeout = o.watchdog_timeout};
}

}  // namespace

CommandGate::CommandGate(const CommandGateOptions& options)
    : options_(options),
      fresh_(checked_seq_options(options)),
      senders_(options.max_tracked_senders) {
  options_.max_tracked_senders = senders_.capacity();  // at least 1
}

void CommandGate::forget_states_before(double t) {
  while (!recent_states_.empty() && recent_states_.front().second < t) recent_states_.pop_front();
}

void CommandGate::published(std::int64_t seq, double now) {
  if (!(options_.max_command_age > 0.0) || options_.clock == ClockMode::kLockstep) return;
  recent_states_.emplace_back(seq, now);
  forget_states_before(now - options_.max_command_age);
}

Decision CommandGate::refuse(Reason reason, std::string field, std::string text) {
  ++refused_;
  Decision d;
  d.verdict = Verdict::kRefused;
  d.reason = reason;
  d.field = std::move(field);
  d.text = std::move(text);
  return d;
}

void CommandGate::engage(FallbackCause cause, const PlantView& view) {
  cause_ = cause;
  rearm_from_ = view.published_seq + 1;
  ++epoch_;
}

Decision CommandGate::offer(const CommandFields& cmd, const PlantView& view) {
  const bool lockstep = options_.clock == ClockMode::kLockstep;
  // The watchdog first: a command that arrives in the tick where the silence reaches the
  // timeout is judged against the fallback it trips (else a new session could take over the
  // dead one's control in that tick without the fallback and a re-arm).
  watchdog(view);
  // 1: header
  if (cmd.sender_id <= 0) {
    return refuse(
        Reason::kOutOfRange, "sender_id",
        fmt::format("sender_id must be > 0 (a random session id), got {}", cmd.sender_id));
  }
  if (cmd.seq < 0) {
    return refuse(Reason::kOutOfRange, "seq", fmt::format("seq must be >= 0, got {}", cmd.seq));
  }
  // 2: size
  if (static_cast<int>(cmd.values.size()) != options_.dof) {
    return refuse(
        Reason::kSizeMismatch, "num_joints",
        fmt::format("command has {} values but the plant has {} joints; send one value per "
                    "arm_state_t.joint_names entry",
                    cmd.values.size(), options_.dof));
  }
  // 3: mode
  if (cmd.mode != kModeTorque && cmd.mode != kModeVoltage) {
    return refuse(Reason::kUnknownCode, "mode",
                  fmt::format("mode {} is not MODE_TORQUE (1) or MODE_VOLTAGE (2)", cmd.mode));
  }
  // 4: finite (only where the values are used)
  if (cmd.armed) {
    for (std::size_t i = 0; i < cmd.values.size(); ++i) {
      if (!std::isfinite(cmd.values[i])) {
        return refuse(Reason::kNotFinite, fmt::format("value[{}]", i),
                      fmt::format("value[{}] is {} in an armed command; every value must be finite",
                                  i, cmd.values[i]));
      }
    }
  }
  // 5: voltage needs motors
  if (cmd.mode == kModeVoltage && !options_.has_motors) {
    return refuse(Reason::kNotAllowed, "mode",
                  "MODE_VOLTAGE but this plant has no motor layer (plant.motors: false); send "
                  "MODE_TORQUE or run the plant with motors");
  }
  // 6: start guard
  if (view.published_seq < 0) {
    return refuse(Reason::kNotAllowed, "",
                  "the plant has not published its first state yet; answer an arm_state_t");
  }
  // 7: plant session
  if (cmd.state_sender_id != view.session) {
    return refuse(
        Reason::kForeignSession, "state_sender_id",
        fmt::format("state_sender_id {} is not this plant's session {} (a command for a previous "
                    "or another plant); answer this plant's arm_state_t",
                    cmd.state_sender_id, view.session));
  }
  if (cmd.state_nonce != view.nonce) {
    return refuse(
        Reason::kForeignSession, "state_nonce",
        fmt::format("state_nonce {} is not this plant start's session_nonce {} (a command for an "
                    "earlier start of plant session {}, e.g. replayed from a log); answer this "
                    "plant's arm_state_t",
                    cmd.state_nonce, view.nonce, view.session));
  }
  // 8: the sender's seq stream (messages::LiveSequence). Judged on a copy, which becomes the
  // sender's stream when the command is accepted, or when it is refused here (that keeps a
  // suspect jump's candidate and the track of older commands); a command refused by a later
  // check leaves the stream as it was.
  SenderStream* known = senders_.find(cmd.sender_id);
  SenderStream trial = known != nullptr ? *known : SenderStream{fresh_, -1};
  const messages::SeqVerdict seq_verdict = trial.seqs.offer(cmd.sender_id, cmd.seq, view.now);
  if (!messages::LiveSequence::accepted(seq_verdict)) {
    if (known != nullptr) *known = trial;  // (an unknown sender's first is always accepted)
    const std::int64_t newest = trial.seqs.newest();
    if (seq_verdict == messages::SeqVerdict::kRepeat && cmd.state_seq == trial.answered) {
      ++duplicates_;
      Decision d;
      d.verdict = Verdict::kIgnoredDuplicate;
      d.reason = Reason::kStale;
      d.field = "seq";
      d.text = fmt::format("seq {} was already accepted (a re-send); ignored", cmd.seq);
      return d;
    }
    if (seq_verdict == messages::SeqVerdict::kSuspectJump) {
      ++jumps_refused_;
      return refuse(
          Reason::kOutOfRange, "seq",
          fmt::format("seq {} jumps more than {} above {}, the last seq accepted from sender {} "
                      "within the last {:.3f} s; taken only if the next command follows it (a "
                      "forged command? run with --auth-key)",
                      cmd.seq, options_.max_seq_jump, newest, cmd.sender_id,
                      options_.watchdog_timeout));
    }
    return refuse(
        Reason::kStale, "seq",
        fmt::format("seq {} is not above {}, the last seq accepted from sender {} (duplicate or "
                    "reordered)",
                    cmd.seq, newest, cmd.sender_id));
  }
  // A re-sync (the newest went silent; a track of older commands) must also answer a newer state
  // than the newest accepted command did: the genuine stream below a forged jump does, a late,
  // reordered or replayed command does not (and is not taken, nor counted in the track).
  if (seq_verdict == messages::SeqVerdict::kResync && cmd.state_seq <= known->answered) {
    return refuse(
        Reason::kStale, "seq",
        fmt::format("seq {} is not above {}, the last seq accepted from sender {}, and answers "
                    "state {}, not one after state {} that command answered (late or replayed)",
                    cmd.seq, known->seqs.newest(), cmd.sender_id, cmd.state_seq, known->answered));
  }
  // 9: one controller session at a time
  if (holder_ != 0 && cmd.sender_id != holder_) {
    const double silent = view.now - holder_heard_;
    if (silent < options_.watchdog_timeout) {
      return refuse(
          Reason::kForeignSession, "sender_id",
          fmt::format(
              "controller session {} holds the plant (heard {:.3f} s ago); another session "
              "is accepted after it has been silent for {:.3f} s: stop the other controller",
              holder_, silent, options_.watchdog_timeout));
    }
  }
  // (A re-sync counts only once accepted: else a replay of the holder's refused commands that
  // re-synchronises and is then refused by check 10 would keep a dead holder's hold.)
  if (cmd.sender_id == holder_ && seq_verdict != messages::SeqVerdict::kResync)
    holder_heard_ = view.now;
  // 10: which state it answers
  if (lockstep) {
    if (cmd.state_seq != view.published_seq) {
      return refuse(
          Reason::kStale, "state_seq",
          fmt::format("lockstep: state_seq {} but the plant waits for the answer to state {}",
                      cmd.state_seq, view.published_seq));
    }
    if (cmd.state_seq == answered_state_) {
      return refuse(
          Reason::kStale, "state_seq",
          fmt::format("lockstep: state {} was already answered by command seq {} of sender {}; "
                      "send exactly one command per state",
                      cmd.state_seq, held_seq_, held_sender_));
    }
  } else {
    if (cmd.state_seq < 0) {
      return refuse(
          Reason::kOutOfRange, "state_seq",
          fmt::format("state_seq must be the seq of an arm_state_t (>= 0), got {}", cmd.state_seq));
    }
    if (cmd.state_seq > view.published_seq) {
      return refuse(
          Reason::kInconsistent, "state_seq",
          fmt::format("state_seq {} answers a state this plant has not published (newest {})",
                      cmd.state_seq, view.published_seq));
    }
    if (options_.max_command_age > 0.0) {
      // The states left are those published in the last max_command_age; one older than the
      // oldest of them (or any, if none is left) was published before that.
      forget_states_before(view.now - options_.max_command_age);
      if (recent_states_.empty() || cmd.state_seq < recent_states_.front().first) {
        return refuse(
            Reason::kStale, "state_seq",
            fmt::format("a late command: state {} was published more than {:.3f} s ago "
                        "(--max-command-age; newest state {}); answer the newest state sooner",
                        cmd.state_seq, options_.max_command_age, view.published_seq));
      }
    }
  }
  // 11: re-arm
  if (cmd.armed && in_fallback() && cmd.state_seq < rearm_from_) {
    return refuse(
        Reason::kNotAllowed, "armed",
        fmt::format("the plant is in its fallback since state {}; to re-arm, answer a state with "
                    "seq >= {} (one showing ARM_FLAG_WATCHDOG_FALLBACK); state_seq was {}",
                    rearm_from_, rearm_from_, cmd.state_seq));
  }

  // Accepted.
  Decision d;
  d.verdict = Verdict::kAccepted;
  ++accepted_;
  if (seq_verdict == messages::SeqVerdict::kResync) ++resyncs_;
  if (cmd.sender_id == holder_) holder_heard_ = view.now;
  trial.answered = cmd.state_seq;
  senders_.record(cmd.sender_id, trial);
  has_command_ = true;
  held_seq_ = cmd.seq;
  held_sender_ = cmd.sender_id;
  held_armed_ = cmd.armed;
  held_mode_ = cmd.mode;
  last_accept_time_ = view.now;
  if (lockstep) answered_state_ = cmd.state_seq;
  if (cmd.armed) {
    holder_ = cmd.sender_id;
    holder_heard_ = view.now;
    if (in_fallback()) {
      cause_ = FallbackCause::kNone;
      d.rearmed = true;
    }
  } else if (!in_fallback()) {
    engage(FallbackCause::kDisarmed, view);
    d.engaged_fallback = true;
  } else if (cause_ == FallbackCause::kNoCommand) {
    cause_ =
        FallbackCause::kDisarmed;  // still the same engagement: hold position and re-arm seq stay
  }
  return d;
}

bool CommandGate::watchdog(const PlantView& view) {
  if (options_.clock == ClockMode::kLockstep || in_fallback()) return false;
  if (view.now - last_accept_time_ < options_.watchdog_timeout) return false;
  engage(FallbackCause::kWatchdog, view);
  ++trips_;
  return true;
}

void CommandGate::reset(const PlantView& view) {
  engage(FallbackCause::kNoCommand, view);
  has_command_ = false;
  held_seq_ = -1;
  held_sender_ = 0;
  held_armed_ = false;
  held_mode_ = 0;
  answered_state_ = -1;
}

}  // namespace arm::plant
