// Filling a refusal_t the way every node does: the node's header fields, what was refused and
// why, the running count, and a line on stderr for the first few (the count stays exact on the
// bus). Header-only; the node publishes.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "arm_msgs/refusal_t.hpp"

namespace arm::messages {

/// What a node refuses: the channel and type it came on, the offending sender and seq (0 and -1
/// when it did not decode), a refusal_t.REASON_* code, the field ("" if none) and the reason.
struct Refused {
  const std::string& channel;
  const char* type;
  std::int64_t sender = 0, seq = -1;
  int reason = 0;
  const std::string& field;
  const std::string& text;
};

/// Fills `r` (header: utime, the node's session, its refusal seq) for `what`; `count` is the
/// node's refusal count including this one. Prints a line on stderr while count <= log_first.
inline void fill_refusal(arm_msgs::refusal_t& r, std::int64_t utime, std::int64_t session,
                         std::int64_t seq, const std::string& node, std::int64_t count,
                         const Refused& what, int log_first) {
  r.utime = utime;
  r.sender_id = session;
  r.seq = seq;
  r.node_name = node;
  r.channel = what.channel;
  r.type_name = what.type;
  r.offending_sender_id = what.sender;
  r.offending_seq = what.seq;
  r.field = what.field;
  r.reason_code = what.reason;
  r.reason = what.text;
  r.num_refused = count;
  if (count <= log_first) {
    fmt::print(stderr, "{}: refused {} on {} (sender {}, seq {}): {}{}\n", node, what.type,
               what.channel, what.sender, what.seq, what.field.empty() ? "" : what.field + ": ",
               what.text);
  }
}

}  // namespace arm::messages
