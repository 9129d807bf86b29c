#include "arm/messages/sender_seq_memory.hpp"

#include <cstddef>
#include <cstdint>

namespace arm::messages {

SenderSeqMemory::SenderSeqMemory(std::size_t capacity) : memory_(capacity) {}

const SenderSeqMemory::Newest* SenderSeqMemory::find(std::int64_t sender) const {
  return memory_.find(sender);
}

bool SenderSeqMemory::is_newer(std::int64_t sender, std::int64_t seq) const {
  const Newest* n = find(sender);
  return n == nullptr || seq > n->seq;
}

void SenderSeqMemory::record(std::int64_t sender, std::int64_t seq, std::int64_t extra) {
  memory_.record(sender, Newest{.seq = seq, .extra = extra});
}

}  // namespace arm::messages
