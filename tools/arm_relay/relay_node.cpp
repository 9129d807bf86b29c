#include "relay_node.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <lcm/lcm-cpp.hpp>

#include "arm/messages/network_namespace.hpp"
#include "arm/messages/node_support.hpp"

namespace arm::relay {
namespace {

constexpr const char* kDirection[2] = {"A->B", "B->A"};
constexpr const char* kLcmSelfTest = "LCM_SELF_TEST";

std::string counters_text(const Counters& c) {
  // (the datagram counters last: scripts read "received N," and "dropped N")
  return fmt::format(
      "received {}, forwarded {}, dropped {}, duplicated {}, reordered {}, echoes suppressed {}, "
      "publish errors {}, datagrams {}, datagram-loss drops {}",
      c.received, c.forwarded, c.dropped, c.duplicated, c.reordered, c.echoes, c.publish_errors,
      c.datagrams, c.datagram_dropped);
}

}  // namespace

Counters& Counters::operator+=(const Counters& o) {
  received += o.received;
  datagrams += o.datagrams;
  datagram_dropped += o.datagram_dropped;
  forwarded += o.forwarded;
  dropped += o.dropped;
  duplicated += o.duplicated;
  reordered += o.reordered;
  echoes += o.echoes;
  publish_errors += o.publish_errors;
  return *this;
}

namespace {

/// Runs f inside network namespace `name` ("" = ours): the LCM instance opened and subscribed
/// in f talks on that namespace's bus afterwards. A namespace that cannot be entered is a BusError.
void in_netns(const std::string& name, const std::function<void()>& f) {
  try {
    messages::in_network_namespace(name, f);
  } catch (const BusError&) {
    throw;
  } catch (const std::runtime_error& e) {
    if (!name.empty() && std::string(e.what()).rfind("network namespace '", 0) == 0) {
      throw BusError(e.what());
    }
    throw;
  }
}

}  // namespace

RelayNode::RelayNode(RelayOptions options)
    : options_(std::move(options)), model_(options_.rules, options_.seed) {
  options_.url_a = messages::url_with_receive_buffer(options_.url_a, options_.recv_buf_size);
  options_.url_b = messages::url_with_receive_buffer(options_.url_b, options_.recv_buf_size);
  const std::string* urls[2] = {&options_.url_a, &options_.url_b};
  const std::string* netns[2] = {&options_.netns_a, &options_.netns_b};
  void (RelayNode::*handlers[2])(const lcm::ReceiveBuffer*, const std::string&) = {
      &RelayNode::on_a, &RelayNode::on_b};
  for (int s = 0; s < 2; ++s) {
    const char name = s == 0 ? 'A' : 'B';
    in_netns(*netns[s], [&] {
      bus_[s] = std::make_unique<lcm::LCM>(*urls[s]);
      if (!bus_[s]->good()) {
        throw BusError(fmt::format("cannot open LCM URL '{}' (bus {})", *urls[s], name));
      }
      if (s == 0 || options_.both_ways) {
        lcm::Subscription* sub = bus_[s]->subscribe(options_.channel, handlers[s], this);
        if (sub == nullptr) {
          throw BusError(fmt::format("cannot subscribe on bus {} to '{}'", name, options_.channel));
        }
        sub->setQueueCapacity(options_.queue_capacity);
        (void)bus_[s]->getFileno();  // the receive socket is made now, in this namespace
      }
    });
  }
}

RelayNode::~RelayNode() = default;

namespace {

/// A 64-bit hash of a payload, 8 bytes a step (FNV-1a's one byte a step costs ~4 ms on a 3.8 MB
/// trajectory, and the relay hashes each message twice). Not for adversaries: it tells the
/// relay's own publications from other traffic.
std::uint64_t payload_hash64(const void* data, std::size_t size, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  auto mix = [&h](std::uint64_t w) {
    h ^= w;
    h *= 0x9e3779b97f4a7c15ULL;
    h ^= h >> 32U;
  };
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    std::uint64_t w = 0;
    std::memcpy(&w, p + i, 8);
    mix(w);
  }
  std::uint64_t tail = 0;
  if (size > i) std::memcpy(&tail, p + i, size - i);
  mix(tail ^ (static_cast<std::uint64_t>(size) << 56U));
  return h;
}

}  // namespace

std::uint64_t RelayNode::echo_key(const std::string& channel, const void* data, std::size_t size) {
  std::uint64_t h = fnv1a64(channel.data(), channel.size());
  const char sep = '\0';
  h = fnv1a64(&sep, 1, h);
  return payload_hash64(data, size, h);
}

void RelayNode::on_a(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  on_message(0, rbuf, channel);
}
void RelayNode::on_b(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  on_message(1, rbuf, channel);
}

void RelayNode::on_message(int side, const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  // LCM's own: udpm publishes it when an instance starts receiving, to test multicast loopback.
  if (channel == kLcmSelfTest) return;
  const double now = messages::steady_seconds();
  // An echo: udpm delivers the relay's own publications on `side` to its subscription there.
  // It was forwarded in the direction that ends on `side`.
  auto& table = echoes_[side];
  const std::uint64_t key = echo_key(channel, rbuf->data, rbuf->data_size);
  if (auto it = table.find(key); it != table.end()) {
    auto& expiries = it->second;
    while (!expiries.empty() && expiries.front() < now) expiries.pop_front();
    if (!expiries.empty()) {
      expiries.pop_front();
      if (expiries.empty()) table.erase(it);
      ++counters_[{1 - side, channel}].echoes;
      return;
    }
    table.erase(it);
  }
  const int direction = side;  // received on A: A->B
  Counters& c = counters_[{direction, channel}];
  ChannelTrack& track = tracks_[{direction, channel}];
  if (!track.name) track.name = std::make_shared<const std::string>(channel);
  ++c.received;
  const std::uint64_t index = track.arrivals++;
  const Decision d = model_.decide(channel, now, direction, rbuf->data_size);
  c.datagrams += d.datagrams;
  if (d.releases.empty()) {
    ++c.dropped;
    if (d.datagram_dropped) ++c.datagram_dropped;
    return;
  }
  if (d.releases.size() > 1) ++c.duplicated;
  const auto* bytes = static_cast<const std::uint8_t*>(rbuf->data);
  auto payload = std::make_shared<const std::vector<std::uint8_t>>(bytes, bytes + rbuf->data_size);
  for (const Release& r : d.releases) {
    queue_.push(Pending{r.time, order_++, direction, index, track.name, payload, key});
  }
}

void RelayNode::release_due(double now) {
  while (!queue_.empty() && queue_.top().time <= now) {
    const Pending p = queue_.top();
    queue_.pop();
    const int target = 1 - p.direction;  // A->B publishes on B
    Counters& c = counters_[{p.direction, *p.channel}];
    ChannelTrack& track = tracks_[{p.direction, *p.channel}];
    if (p.index + 1 < track.max_released) {
      ++c.reordered;
    } else {
      track.max_released = p.index + 1;
    }
    if (options_.both_ways) {  // only then does the relay read `target`, and see the echo
      echoes_[target][p.key].push_back(now + options_.echo_window);
    }
    if (bus_[target]->publish(*p.channel, p.payload->data(),
                              static_cast<unsigned int>(p.payload->size())) == 0) {
      ++c.forwarded;
    } else {
      ++c.publish_errors;
    }
  }
}

void RelayNode::expire_echoes(double now) {
  for (auto& table : echoes_) {
    for (auto it = table.begin(); it != table.end();) {
      auto& expiries = it->second;
      while (!expiries.empty() && expiries.front() < now) expiries.pop_front();
      it = expiries.empty() ? table.erase(it) : std::next(it);
    }
  }
}

int RelayNode::run() {
  start_ = messages::steady_seconds();
  double next_progress = options_.progress > 0.0 ? start_ + options_.progress : HUGE_VAL;
  double next_sweep = start_ + 0.25;
  const int sides = options_.both_ways ? 2 : 1;
  pollfd fds[2] = {};
  for (int s = 0; s < sides; ++s) fds[s] = {bus_[s]->getFileno(), POLLIN, 0};
  int rc = 0;
  while (!stop_.load() && !messages::stop_signalled()) {
    double now = messages::steady_seconds();
    release_due(now);
    if (options_.duration > 0.0 && now - start_ >= options_.duration) break;
    if (now >= next_progress) {
      std::fprintf(stderr, "%s\n", progress_line(now).c_str());
      next_progress += options_.progress;
    }
    if (now >= next_sweep) {
      expire_echoes(now);
      next_sweep = now + 0.25;
    }
    double wake = std::min({next_progress, next_sweep, now + 0.1});
    if (!queue_.empty()) wake = std::min(wake, queue_.top().time);
    if (options_.duration > 0.0) wake = std::min(wake, start_ + options_.duration);
    const double wait = std::max(0.0, wake - now);
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(wait);
    ts.tv_nsec = static_cast<long>((wait - static_cast<double>(ts.tv_sec)) * 1e9);
    for (auto& f : fds) f.revents = 0;
    const int n = ppoll(fds, static_cast<nfds_t>(sides), &ts, nullptr);
    if (n < 0) {
      if (errno == EINTR) continue;
      std::fprintf(stderr, "arm-relay: poll failed: %s\n", std::strerror(errno));
      rc = 3;
      break;
    }
    for (int s = 0; s < sides; ++s) {
      if ((fds[s].revents & POLLIN) == 0) continue;
      // Take what is queued now (bounded, so releases stay on time under a flood).
      for (int k = 0; k < 64; ++k) {
        const int h = bus_[s]->handleTimeout(0);
        if (h < 0) {
          std::fprintf(stderr, "arm-relay: LCM receive failed on bus %c\n", s == 0 ? 'A' : 'B');
          rc = 3;
          break;
        }
        if (h == 0) break;
      }
    }
    if (rc != 0) break;
  }
  pending_at_exit_ = queue_.size();
  return rc;
}

std::string RelayNode::banner() const {
  std::string rules;
  for (const FaultRule& r : model_.rules()) rules += " [" + r.text + "]";
  auto side = [](const std::string& url, const std::string& ns) {
    return ns.empty() ? url : url + " (netns " + ns + ")";
  };
  return fmt::format("arm-relay: {} {} {} channels '{}', seed {}, rules:{}",
                     side(options_.url_a, options_.netns_a), options_.both_ways ? "<->" : "->",
                     side(options_.url_b, options_.netns_b), options_.channel, options_.seed,
                     rules.empty() ? " none" : rules);
}

Counters RelayNode::totals(int direction) const {
  Counters t;
  for (const auto& [key, c] : counters_) {
    if (key.first == direction) t += c;
  }
  return t;
}

std::string RelayNode::progress_line(double now) const {
  Counters t = totals(0);
  t += totals(1);
  return fmt::format("arm-relay: {:.1f} s: {}, queued {}", now - start_, counters_text(t),
                     queue_.size());
}

std::string RelayNode::summary_line() const {
  std::string out;
  for (int d = 0; d < (options_.both_ways ? 2 : 1); ++d) {
    out += fmt::format("arm-relay {} total: {}\n", kDirection[d], counters_text(totals(d)));
    for (const auto& [key, c] : counters_) {
      if (key.first == d) {
        out += fmt::format("arm-relay {} {}: {}\n", kDirection[d], key.second, counters_text(c));
      }
    }
  }
  out += fmt::format("arm-relay: pending at exit {} (not released)", pending_at_exit_);
  return out;
}

}  // namespace arm::relay
