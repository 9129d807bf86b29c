// relay_probe: the bus end of arm-relay's netns test. Publishes N numbered messages on one LCM
// URL and counts what arrives on one or two others.
//   relay_probe --publish URL --listen URL [--listen URL] [--channel NAME] [--count N]
//               [--interval S] [--quiet S] [--size BYTES] [--list FILE]
// Each message is `size` bytes: its number (uint32, big-endian), its publication time on the
// steady clock (uint64 ns, big-endian; CLOCK_MONOTONIC is one clock for every namespace), then the
// bytes (number + k) & 0xff, so a corrupted payload is told apart. After publishing it listens
// until no message has arrived for `quiet` seconds, then prints, per listened URL, one line:
//   listen K: received R distinct D duplicates U reordered O corrupt C latency_ms min A median M
//   max X
// and with --list the numbers in arrival order (one per line, "K N") to FILE. With --count 0 it
// only listens (for the far side of a relay between namespaces). Exit 0, or 3 when a URL cannot
// be opened.
#include <poll.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "arm/messages/node_support.hpp"

namespace {

constexpr std::size_t kHeader = 12;  // number (4 bytes), publication time [ns] (8 bytes)

struct Listener {
  std::unique_ptr<lcm::LCM> bus;
  std::vector<std::uint32_t> numbers;
  std::vector<double> latencies;  // [s] steady clock: arrival - publication
  std::uint64_t corrupt = 0;
  std::size_t size = 0;
  double last = 0.0;

  void on(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    last = arm::messages::steady_seconds();
    const auto* b = static_cast<const std::uint8_t*>(rbuf->data);
    if (rbuf->data_size != size || size < kHeader) {
      ++corrupt;
      return;
    }
    const std::uint32_t n = (std::uint32_t{b[0]} << 24U) | (std::uint32_t{b[1]} << 16U) |
                            (std::uint32_t{b[2]} << 8U) | std::uint32_t{b[3]};
    std::uint64_t sent_ns = 0;
    for (std::size_t k = 4; k < kHeader; ++k) sent_ns = (sent_ns << 8U) | b[k];
    for (std::size_t k = kHeader; k < size; ++k) {
      if (b[k] != static_cast<std::uint8_t>((n + k) & 0xffU)) {
        ++corrupt;
        return;
      }
    }
    numbers.push_back(n);
    latencies.push_back(last - static_cast<double>(sent_ns) * 1e-9);
  }
};

void pump(std::vector<std::unique_ptr<Listener>>& listeners, double seconds) {
  std::vector<pollfd> fds;
  fds.reserve(listeners.size());
  for (auto& l : listeners) fds.push_back({l->bus->getFileno(), POLLIN, 0});
  // ppoll: sub-millisecond waits without spinning (poll's milliseconds would round 0.5 ms to 0).
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(seconds);
  ts.tv_nsec = static_cast<long>((seconds - static_cast<double>(ts.tv_sec)) * 1e9);
  if (ppoll(fds.data(), fds.size(), &ts, nullptr) <= 0) return;
  for (std::size_t i = 0; i < fds.size(); ++i) {
    if ((fds[i].revents & POLLIN) != 0) listeners[i]->bus->handleTimeout(0);
  }
}

}  // namespace

static int run_probe(int argc, char** argv) {
  std::string publish_url, channel = "RELAY_PROBE", list_file;
  std::vector<std::string> listen_urls;
  int count = 1000;
  double interval = 0.0005, quiet = 0.5, max_listen = 10.0;
  std::size_t size = 64;
  CLI::App app{"relay_probe: publishes numbered messages and counts what arrives"};
  app.add_option("--publish", publish_url, "LCM URL to publish on")->required();
  app.add_option("--listen", listen_urls, "LCM URL to listen on (repeatable)")->required();
  app.add_option("--channel", channel, "channel");
  app.add_option("--count", count, "messages to publish")->check(CLI::NonNegativeNumber);
  app.add_option("--interval", interval, "[s] between publications");
  app.add_option("--quiet", quiet, "[s] of silence that ends listening");
  app.add_option("--max-listen", max_listen,
                 "[s] listening ends after this long after the last publication in any case (a "
                 "relay that loops would never fall quiet); with --count 0 the first message is "
                 "awaited this long");
  app.add_option("--size", size, "[bytes] per message (>= 12)")->check(CLI::Range(12, 60000));
  app.add_option("--list", list_file, "write the arrival order here");
  CLI11_PARSE(app, argc, argv);

  std::vector<std::unique_ptr<Listener>> listeners;
  for (const auto& url : listen_urls) {
    auto l = std::make_unique<Listener>();
    l->bus = std::make_unique<lcm::LCM>(url);
    l->size = size;
    if (!l->bus->good()) {
      std::fprintf(stderr, "relay_probe: cannot open %s\n", url.c_str());
      return 3;
    }
    l->bus->subscribe(channel, &Listener::on, l.get())->setQueueCapacity(1000000);
    listeners.push_back(std::move(l));
  }
  // The publisher: one URL equal to a listened one shares nothing; a separate instance.
  lcm::LCM pub(publish_url);
  if (!pub.good()) {
    std::fprintf(stderr, "relay_probe: cannot open %s\n", publish_url.c_str());
    return 3;
  }
  std::vector<std::uint8_t> buf(size);
  const double start = arm::messages::steady_seconds();
  for (int i = 0; i < count; ++i) {
    const auto n = static_cast<std::uint32_t>(i);
    buf[0] = static_cast<std::uint8_t>(n >> 24U);
    buf[1] = static_cast<std::uint8_t>(n >> 16U);
    buf[2] = static_cast<std::uint8_t>(n >> 8U);
    buf[3] = static_cast<std::uint8_t>(n);
    const auto sent_ns = static_cast<std::uint64_t>(arm::messages::steady_seconds() * 1e9);
    for (std::size_t k = 4; k < kHeader; ++k) {
      buf[k] = static_cast<std::uint8_t>(sent_ns >> (8U * (kHeader - 1 - k)));
    }
    for (std::size_t k = kHeader; k < size; ++k) {
      buf[k] = static_cast<std::uint8_t>((n + k) & 0xffU);
    }
    pub.publish(channel, buf.data(), static_cast<unsigned int>(size));
    // Listen between publications (so no receive queue overflows) until the next one is due.
    const double due = start + (i + 1) * interval;
    double now = arm::messages::steady_seconds();
    while (now < due) {
      pump(listeners, due - now);
      now = arm::messages::steady_seconds();
    }
  }
  const double published = arm::messages::steady_seconds();
  double last = count > 0 ? published : 0.0;
  for (;;) {
    pump(listeners, 0.01);
    const double now = arm::messages::steady_seconds();
    for (auto& l : listeners) last = std::max(last, l->last);
    if (last > 0.0 && now - last >= quiet) break;
    if (now - published >= max_listen) {
      std::fprintf(stderr, "relay_probe: still receiving after --max-listen %g s\n", max_listen);
      break;
    }
  }
  FILE* list = list_file.empty() ? nullptr : std::fopen(list_file.c_str(), "w");
  for (std::size_t k = 0; k < listeners.size(); ++k) {
    const auto& l = *listeners[k];
    const std::set<std::uint32_t> distinct(l.numbers.begin(), l.numbers.end());
    std::uint64_t reordered = 0;
    std::int64_t max_seen = -1;
    for (const std::uint32_t n : l.numbers) {
      if (static_cast<std::int64_t>(n) < max_seen) ++reordered;
      max_seen = std::max(max_seen, static_cast<std::int64_t>(n));
      if (list != nullptr) std::fprintf(list, "%zu %u\n", k, n);
    }
    std::vector<double> lat = l.latencies;
    std::sort(lat.begin(), lat.end());
    auto ms = [&](double q) {
      return lat.empty()
                 ? 0.0
                 : 1e3 * lat[static_cast<std::size_t>(q * static_cast<double>(lat.size() - 1))];
    };
    std::printf(
        "listen %zu: received %zu distinct %zu duplicates %zu reordered %llu corrupt %llu "
        "latency_ms min %.3f median %.3f max %.3f\n",
        k, l.numbers.size(), distinct.size(), l.numbers.size() - distinct.size(),
        static_cast<unsigned long long>(reordered), static_cast<unsigned long long>(l.corrupt),
        ms(0.0), ms(0.5), ms(1.0));
  }
  if (list != nullptr) std::fclose(list);
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run_probe(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "relay_probe: %s\n", e.what());
    return 3;
  }
}
