#include "arm/messages/sender_seq_memory.hpp"

#include <algorithm>
#include <cstddef>

namespace arm::messages {

// No reserve(capacity): the entries grow with the senders actually heard.
SenderSeqMemory::SenderSeqMemory(std::size_t capacity)
    : capacity_(std::max<std::size_t>(1, capacity)) {}

std::size_t SenderSeqMemory::index_of(std::int64_t sender) const {
  const auto it = std::find_if(entries_.begin(), entries_.end(),
                               [sender](const Entry& e) { return e.sender == sender; });
  return static_cast<std::size_t>(it - entries_.begin());
}

const SenderSeqMemory::Newest* SenderSeqMemory::find(std::int64_t sender) const {
  const std::size_t i = index_of(sender);
  return i == entries_.size() ? nullptr : &entries_[i].newest;
}

bool SenderSeqMemory::is_newer(std::int64_t sender, std::int64_t seq) const {
  const Newest* n = find(sender);
  return n == nullptr || seq > n->seq;
}

void SenderSeqMemory::record(std::int64_t sender, std::int64_t seq, std::int64_t extra) {
  auto it = entries_.begin() + static_cast<std::ptrdiff_t>(index_of(sender));
  if (it == entries_.end()) {
    if (entries_.size() < capacity_) {
      it = entries_.emplace(entries_.end());
    } else {
      it = std::min_element(entries_.begin(), entries_.end(),
                            [](const Entry& a, const Entry& b) { return a.used < b.used; });
    }
    it->sender = sender;
  }
  it->newest = {.seq = seq, .extra = extra};
  it->used = ++clock_;
}

}  // namespace arm::messages
