#include "arm/messages/node_support.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <random>

namespace arm::messages {

namespace {

std::atomic<void (*)(void*)> g_stop{nullptr};
std::atomic<void*> g_target{nullptr};
std::atomic<bool> g_signalled{false};

extern "C" void on_stop_signal(int /*signo*/) {
  g_signalled.store(true);
  void (*stop)(void*) = g_stop.load();
  if (stop != nullptr) stop(g_target.load());
}

}  // namespace

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::int64_t random_session_id() {
  std::random_device rd;
  for (;;) {
    const std::uint64_t r = (std::uint64_t{rd()} << 32) ^ std::uint64_t{rd()};
    const auto id = static_cast<std::int64_t>(r >> 2);  // 62 bits: positive
    if (id > 0) return id;
  }
}

std::int64_t random_nonce() {
  std::random_device rd;
  for (;;) {
    const std::uint64_t r = (std::uint64_t{rd()} << 32) ^ std::uint64_t{rd()};
    if (r != 0) return static_cast<std::int64_t>(r);
  }
}

std::int64_t digest_nonce(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a 64 offset basis and prime
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  h ^= h >> 30;  // splitmix64's finaliser: every input bit reaches every output bit
  h *= 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebULL;
  h ^= h >> 31;
  return h == 0 ? 1 : static_cast<std::int64_t>(h);
}

bool valid_channel_prefix(const std::string& p) {
  if (p.empty() || p.front() == '/' || p.back() == '/') return false;
  return std::all_of(p.begin(), p.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '/';
  });
}

void install_stop_handler(void (*stop)(void*), void* target) {
  g_target.store(target);
  g_stop.store(stop);
  // A signal that came before the node existed still stops it.
  if (stop != nullptr && g_signalled.load()) stop(target);
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void remove_stop_handler() {
  g_stop.store(nullptr);
  g_target.store(nullptr);
}

bool stop_signalled() { return g_signalled.load(); }

std::string url_with_receive_buffer(const std::string& url, int bytes) {
  if (bytes <= 0 || url.rfind("udpm://", 0) != 0) return url;
  if (url.find("recv_buf_size=") != std::string::npos) return url;
  return url + (url.find('?') == std::string::npos ? '?' : '&') +
         "recv_buf_size=" + std::to_string(bytes);
}

}  // namespace arm::messages
