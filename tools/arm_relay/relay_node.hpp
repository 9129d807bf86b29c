// The arm-relay node: forwards LCM traffic from bus A to bus B (and B to A with both_ways)
// through a FaultModel, releasing messages in time order from a priority queue serviced by one
// thread that polls both LCM instances' file descriptors.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <queue>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "fault_model.hpp"

namespace lcm {
class LCM;
struct ReceiveBuffer;
}  // namespace lcm

namespace arm::relay {

/// An LCM URL that cannot be opened.
class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RelayOptions {
  std::string url_a;             ///< bus A (messages received here go to B)
  std::string url_b;             ///< bus B
  std::string netns_a;           ///< network namespace of bus A ('ip netns' name), "" = ours
  std::string netns_b;           ///< network namespace of bus B
  std::string channel = ".*";    ///< channels forwarded (LCM regex, whole name)
  bool both_ways = false;        ///< also forward B -> A
  std::vector<FaultRule> rules;  ///< first match wins; channels without a match pass untouched
  std::uint64_t seed = 1;
  double progress = 0.0;       ///< [s] period of the progress line on stderr, 0 = none
  double echo_window = 1.0;    ///< [s] how long a forwarded message's echo is expected
  double duration = 0.0;       ///< [s] stop after this long, 0 = until SIGINT/SIGTERM
  int queue_capacity = 10000;  ///< LCM's per-subscription receive queue [messages]
  /// [bytes] SO_RCVBUF asked for on a udpm:// URL without recv_buf_size (0 = leave it): a
  /// multi-megabyte message arrives as a burst of 64 KB datagrams that must all fit. Linux caps
  /// the request at net.core.rmem_max and doubles it, so 8 MiB asks for all of a 4 MiB rmem_max.
  int recv_buf_size = 8 << 20;
};

/// Counters of one direction and channel.
struct Counters {
  std::uint64_t received = 0;          ///< messages taken from the source bus (echoes not included)
  std::uint64_t forwarded = 0;         ///< publications on the other bus (a duplicate counts twice)
  std::uint64_t datagrams = 0;         ///< UDP datagrams LCM used for the received messages
  std::uint64_t dropped = 0;           ///< messages the loss or datagram_loss rule dropped
  std::uint64_t datagram_dropped = 0;  ///< of them, by datagram_loss
  std::uint64_t duplicated = 0;        ///< messages released twice
  std::uint64_t reordered = 0;         ///< releases overtaken by a message that arrived later
  std::uint64_t echoes = 0;            ///< our own publications seen again and not forwarded back
  std::uint64_t publish_errors = 0;
  Counters& operator+=(const Counters& o);
};

class RelayNode {
 public:
  explicit RelayNode(RelayOptions options);  ///< throws BusError
  ~RelayNode();
  RelayNode(const RelayNode&) = delete;
  RelayNode& operator=(const RelayNode&) = delete;
  RelayNode(RelayNode&&) = delete;
  RelayNode& operator=(RelayNode&&) = delete;

  int run();
  void request_stop() { stop_.store(true); }
  [[nodiscard]] std::string banner() const;
  [[nodiscard]] std::string summary_line() const;
  [[nodiscard]] std::string progress_line(double now) const;

  /// Counters by (direction 0 = A->B, 1 = B->A, channel).
  [[nodiscard]] const std::map<std::pair<int, std::string>, Counters>& counters() const {
    return counters_;
  }

 private:
  struct Pending {
    double time;
    std::uint64_t order;  // insertion order: equal times leave in arrival order
    int direction;
    std::uint64_t index;  // arrival number on its (direction, channel)
    std::shared_ptr<const std::string> channel;
    std::shared_ptr<const std::vector<std::uint8_t>> payload;
    std::uint64_t key;  // echo_key(channel, payload), computed once at arrival
    bool operator>(const Pending& o) const {
      return time != o.time ? time > o.time : order > o.order;
    }
  };
  struct ChannelTrack {
    std::shared_ptr<const std::string> name;
    std::uint64_t arrivals = 0;
    std::uint64_t max_released = 0;  // highest arrival number released + 1 (0 = none yet)
  };

  void on_a(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_b(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_message(int side, const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void release_due(double now);
  void expire_echoes(double now);
  [[nodiscard]] Counters totals(int direction) const;
  static std::uint64_t echo_key(const std::string& channel, const void* data, std::size_t size);

  RelayOptions options_;
  FaultModel model_;
  std::unique_ptr<lcm::LCM> bus_[2];
  std::atomic<bool> stop_{false};
  std::priority_queue<Pending, std::vector<Pending>, std::greater<>> queue_;
  std::uint64_t order_ = 0;
  std::map<std::pair<int, std::string>, Counters> counters_;
  std::map<std::pair<int, std::string>, ChannelTrack> tracks_;
  // Per bus: hashes of what the relay published there, each with the times its echoes expire.
  std::unordered_map<std::uint64_t, std::deque<double>> echoes_[2];
  double start_ = 0.0;
  std::uint64_t pending_at_exit_ = 0;
};

}  // namespace arm::relay
