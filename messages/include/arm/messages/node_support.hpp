// What every bus node needs besides its own logic: a session id, a monotonic clock, a check of
// channel prefixes, and a main loop that stops cleanly on SIGINT and SIGTERM.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

namespace arm::messages {

/// [s] a monotonic wall clock (steady_clock), for timeouts and realtime loops.
double steady_seconds();

/// A random positive 62-bit id for a node's session (sender_id), so 0 and -1 stay "none".
std::int64_t random_session_id();

/// A random non-zero 64-bit value from std::random_device: a plant start's session_nonce
/// (arm_state_t), which commands echo, so that 0 stays "none".
std::int64_t random_nonce();

/// A non-zero 64-bit digest (FNV-1a, then a splitmix64 finaliser) of `bytes`: the same bytes
/// give the same value on every run and machine. Not a secret and not a MAC: for the fixed
/// session_nonce of runs that must repeat byte for byte.
std::int64_t digest_nonce(const std::string& bytes);

/// `url` with recv_buf_size=`bytes` added when it is a udpm:// URL without one (others, and
/// bytes <= 0, unchanged). LCM caps the request at net.core.rmem_max.
std::string url_with_receive_buffer(const std::string& url, int bytes);

/// True for a channel prefix of letters, digits, '_', '-' and inner '/'.
bool valid_channel_prefix(const std::string& prefix);

/// Installs SIGINT/SIGTERM handlers that call stop(target) (async-signal-safe callers only:
/// the nodes' request_stop() sets an atomic flag). No SA_RESTART: a blocking wait returns EINTR
/// and the loop sees the stop. Call it with nullptr early (before the node exists) so that a
/// signal during start-up is remembered; a later call with the node stops it at once then.
void install_stop_handler(void (*stop)(void*), void* target);
void remove_stop_handler();
[[nodiscard]] bool stop_signalled();

/// Runs node.run() with the handlers installed, printing node.banner() before and
/// node.summary_line() after on stderr; returns run()'s exit code.
template <typename Node>
int run_until_signalled(Node& node) {
  install_stop_handler([](void* n) { static_cast<Node*>(n)->request_stop(); }, &node);
  std::fprintf(stderr, "%s\n", node.banner().c_str());
  const int rc = node.run();
  remove_stop_handler();
  std::fprintf(stderr, "%s%s\n", node.summary_line().c_str(),
               stop_signalled() ? " (stopped by signal)" : "");
  return rc;
}

}  // namespace arm::messages
