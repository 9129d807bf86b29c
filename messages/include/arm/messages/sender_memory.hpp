// A value per sender, for at most `capacity` senders: the bounded memory behind the nodes' replay
// rules. SenderSeqMemory (the newest seq per sender: the controller's selections) and the plant's
// command gate (a messages::LiveSequence per controller session, plant/node/command_gate.hpp)
// keep their values in one.
//
// Recording a new sender when `capacity` are held forgets the least recently recorded one (a
// sender that went silent, not one still sending). A forgotten sender's next message is judged
// as its first. Looking up, or changing a value through find(), is not a use. Pure (no bus, no
// clock); a linear search, as the capacities used (64) are small.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace arm::messages {

template <class Value>
class SenderMemory {
 public:
  /// `capacity` senders at most (0 is taken as 1).
  explicit SenderMemory(std::size_t capacity) : capacity_(std::max<std::size_t>(1, capacity)) {}

  /// The value of `sender`, or nullptr if it is not remembered (never recorded or forgotten).
  [[nodiscard]] const Value* find(std::int64_t sender) const {
    const std::size_t i = index_of(sender);
    return i == entries_.size() ? nullptr : &entries_[i].value;
  }
  [[nodiscard]] Value* find(std::int64_t sender) {
    const std::size_t i = index_of(sender);
    return i == entries_.size() ? nullptr : &entries_[i].value;
  }

  /// Makes `value` the one of `sender` and the sender the most recently used; forgets the least
  /// recently recorded sender first if `sender` is new and the memory is full.
  void record(std::int64_t sender, Value value) {
    auto it = entries_.begin() + static_cast<std::ptrdiff_t>(index_of(sender));
    if (it != entries_.end()) {
      it->value = std::move(value);
      it->used = ++clock_;
    } else if (entries_.size() < capacity_) {
      entries_.push_back(Entry{sender, std::move(value), ++clock_});
    } else {
      it = std::min_element(entries_.begin(), entries_.end(),
                            [](const Entry& a, const Entry& b) { return a.used < b.used; });
      *it = Entry{sender, std::move(value), ++clock_};
    }
  }

  [[nodiscard]] std::size_t size() const { return entries_.size(); }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }

 private:
  struct Entry {
    std::int64_t sender = 0;
    Value value;
    std::uint64_t used = 0;  // stamp of the last record(), for the least-recently-used choice
  };
  [[nodiscard]] std::size_t index_of(std::int64_t sender) const {  // size() if not remembered
    const auto it = std::find_if(entries_.begin(), entries_.end(),
                                 [sender](const Entry& e) { return e.sender == sender; });
    return static_cast<std::size_t>(it - entries_.begin());
  }

  // No reserve(capacity): the entries grow with the senders actually heard.
  std::vector<Entry> entries_;
  std::size_t capacity_;
  std::uint64_t clock_ = 0;
};

}  // namespace arm::messages
