// The newest sequence number seen from each sender, for the replay rule of the controller's
// selections (ControllerNode::on_select). A message whose seq is not above the newest one
// recorded from its sender is a duplicate, a reordered message or a replay. (The plant's command
// gate judges seqs by messages::LiveSequence per sender instead, check 8 of
// plant/node/command_gate.hpp, in the same bounded memory.)
//
// Memory is bounded (messages::SenderMemory): at most `capacity` senders are remembered;
// recording a new sender when that many are held forgets the least recently recorded one (a
// sender that went silent, not one still sending). A forgotten sender's next message is judged
// as its first. Pure (no bus, no clock).
#pragma once

#include <cstddef>
#include <cstdint>

#include "arm/messages/sender_memory.hpp"

namespace arm::messages {

class SenderSeqMemory {
 public:
  /// What is remembered of one sender.
  struct Newest {
    std::int64_t seq = -1;
    std::int64_t extra = 0;  ///< one value the caller keeps with the seq
  };

  /// `capacity` senders at most (0 is taken as 1).
  explicit SenderSeqMemory(std::size_t capacity);

  /// The newest recorded from `sender`, or nullptr if it is not remembered (never recorded or
  /// forgotten). Looking does not count as a use.
  [[nodiscard]] const Newest* find(std::int64_t sender) const;

  /// True if `seq` is above the newest seq recorded from `sender`, or the sender is not
  /// remembered.
  [[nodiscard]] bool is_newer(std::int64_t sender, std::int64_t seq) const;

  /// Makes (seq, extra) the newest from `sender` and the sender the most recently used; forgets
  /// the least recently recorded sender first if `sender` is new and the memory is full. Does not
  /// check that seq is newer (the caller's rule decides what it records).
  void record(std::int64_t sender, std::int64_t seq, std::int64_t extra = 0);

  [[nodiscard]] std::size_t size() const { return memory_.size(); }
  [[nodiscard]] std::size_t capacity() const { return memory_.capacity(); }

 private:
  SenderMemory<Newest> memory_;
};

}  // namespace arm::messages
