// safety_forge: the fault tests' forger (tests/safety). Publishes unsigned arm_state_t
// messages that claim to come from a plant session, as anyone on the bus can:
//   safety_forge --lcm-url URL --channel P/ARM_STATE --sender S --seq N [--count K] [--joints J]
//                [--sniff-nonce]
// K states (default 1) back to back with seqs N, N + 1, ..., stamped with the wall time, every
// joint at q = qd = 0, no flags; session_nonce 0, or with --sniff-nonce the nonce of the next
// state of session S heard on the channel (up to 5 s): a forger of the plant's own session. And
// garbage, for bench/flood_bench.sh:
//   safety_forge --lcm-url URL --channel CH --garbage BYTES --rate HZ --duration S
// publishes BYTES random bytes (a valid LCM datagram whose payload is not a message) on CH at
// HZ for S seconds (in bursts every millisecond) and prints how many it sent. And commands:
//   safety_forge --lcm-url URL --channel P/ARM_COMMAND --copy-command --seq-offset N [--count K]
// waits (up to 5 s) for the next arm_command_t on the channel, then publishes K unsigned copies
// of it with seqs seq + N, seq + N + 1, ..., stamped with the wall time: a forger who sniffs one
// genuine command and re-sends it with the controller's session and a seq far ahead.
// Exit 0 when all were published, 2 on bad usage, 3 if the bus failed, 4 if no command came.
#include <fmt/format.h>

#include <arm_msgs/arm_command_t.hpp>
#include <arm_msgs/arm_state_t.hpp>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace {

int garbage(std::map<std::string, std::string>& opt) {
  const auto bytes = static_cast<std::size_t>(std::stoul(opt["--garbage"]));
  const double rate = std::stod(opt.count("--rate") ? opt["--rate"] : "1000");
  const double duration = std::stod(opt.count("--duration") ? opt["--duration"] : "1");
  if (bytes < 1 || !(rate > 0.0) || !(duration > 0.0) || !opt.count("--lcm-url") ||
      !opt.count("--channel")) {
    fmt::print(stderr,
               "usage: safety_forge --lcm-url URL --channel CH --garbage BYTES --rate HZ "
               "--duration S\n");
    return 2;
  }
  lcm::LCM lcm(opt["--lcm-url"]);
  if (!lcm.good()) return 3;
  std::mt19937_64 rng(1);
  std::vector<std::uint8_t> buf(bytes);
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  long long sent = 0, failed = 0;
  for (long tick = 1;; ++tick) {
    const double t = 1e-3 * static_cast<double>(tick);
    if (t > duration) break;
    const auto target = static_cast<long long>(rate * t);
    for (; sent < target; ++sent) {
      for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
      if (lcm.publish(opt["--channel"], buf.data(), static_cast<unsigned int>(bytes)) != 0)
        ++failed;
    }
    std::this_thread::sleep_until(t0 + std::chrono::microseconds(1000 * tick));
  }
  const double wall = std::chrono::duration<double>(clock::now() - t0).count();
  fmt::print("safety_forge: garbage sent {} ({} failed) of {} bytes on {} in {:.3f} s\n", sent,
             failed, bytes, opt["--channel"], wall);
  return 0;
}

// The session_nonce of the next state of `sender` on `channel` (up to 5 s).
std::optional<std::int64_t> sniff_nonce(lcm::LCM& lcm, const std::string& channel,
                                        std::int64_t sender) {
  struct Listener {
    std::int64_t sender = 0;
    std::optional<std::int64_t> nonce;
    void on(const lcm::ReceiveBuffer* rbuf, const std::string&) {
      arm_msgs::arm_state_t st;
      if (!nonce && st.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) > 0 &&
          st.sender_id == sender)
        nonce = st.session_nonce;
    }
  } listener;
  listener.sender = sender;
  auto* sub = lcm.subscribe(channel, &Listener::on, &listener);
  for (int k = 0; k < 50 && !listener.nonce; ++k) lcm.handleTimeout(100);
  lcm.unsubscribe(sub);
  return listener.nonce;
}

// --copy-command: the first command heard, re-sent unsigned with seq + N + k.
int copy_command(std::map<std::string, std::string>& opt) {
  if (!opt.count("--lcm-url") || !opt.count("--channel") || !opt.count("--seq-offset")) {
    fmt::print(stderr,
               "usage: safety_forge --lcm-url URL --channel CH --copy-command --seq-offset N "
               "[--count K]\n");
    return 2;
  }
  const std::int64_t offset = std::stoll(opt["--seq-offset"]);
  const long count = std::stol(opt["--count"]);
  if (count < 1) {
    fmt::print(stderr, "safety_forge: --count must be >= 1\n");
    return 2;
  }
  lcm::LCM lcm(opt["--lcm-url"]);
  if (!lcm.good()) {
    fmt::print(stderr, "safety_forge: cannot open LCM at '{}'\n", opt["--lcm-url"]);
    return 3;
  }
  struct Listener {
    std::optional<arm_msgs::arm_command_t> heard;
    void on(const lcm::ReceiveBuffer* rbuf, const std::string&) {
      arm_msgs::arm_command_t c;
      if (!heard && c.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) > 0) heard = c;
    }
  } listener;
  auto* sub = lcm.subscribe(opt["--channel"], &Listener::on, &listener);
  for (int k = 0; k < 50 && !listener.heard; ++k) lcm.handleTimeout(100);
  lcm.unsubscribe(sub);
  const std::optional<arm_msgs::arm_command_t>& heard = listener.heard;
  if (!heard) {
    fmt::print(stderr, "safety_forge: no arm_command_t on {} within 5 s\n", opt["--channel"]);
    return 4;
  }
  arm_msgs::arm_command_t c = *heard;
  const std::int64_t genuine = c.seq;
  c.mac_length = 0;  // unsigned
  c.mac.clear();
  for (long k = 0; k < count; ++k) {
    c.seq = genuine + offset + k;
    c.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                  std::chrono::system_clock::now().time_since_epoch())
                  .count();
    if (lcm.publish(opt["--channel"], &c) != 0) {
      fmt::print(stderr, "safety_forge: publish on {} failed\n", opt["--channel"]);
      return 3;
    }
  }
  fmt::print("safety_forge: {} command(s) of session {} from seq {} (copied from seq {}) on {}\n",
             count, c.sender_id, genuine + offset, genuine, opt["--channel"]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> opt{{"--count", "1"}, {"--joints", "2"}};
  for (int i = 1; i < argc; ++i) {
    if (std::string_view(argv[i]) == "--copy-command" ||
        std::string_view(argv[i]) == "--sniff-nonce") {
      opt.try_emplace(argv[i], "1");
    } else if (i + 1 < argc) {
      opt[argv[i]] = argv[i + 1];
      ++i;
    }
  }
  if (opt.count("--garbage")) return garbage(opt);
  if (opt.count("--copy-command")) return copy_command(opt);
  if (!opt.count("--lcm-url") || !opt.count("--channel") || !opt.count("--sender") ||
      !opt.count("--seq")) {
    fmt::print(stderr,
               "usage: safety_forge --lcm-url URL --channel CH --sender S --seq N [--count K] "
               "[--joints J]\n");
    return 2;
  }
  const std::int64_t sender = std::stoll(opt["--sender"]), seq = std::stoll(opt["--seq"]);
  const long count = std::stol(opt["--count"]);
  const int n = std::stoi(opt["--joints"]);
  if (count < 1 || n < 1) {
    fmt::print(stderr, "safety_forge: --count and --joints must be >= 1\n");
    return 2;
  }
  lcm::LCM lcm(opt["--lcm-url"]);
  if (!lcm.good()) {
    fmt::print(stderr, "safety_forge: cannot open LCM at '{}'\n", opt["--lcm-url"]);
    return 3;
  }
  arm_msgs::arm_state_t s{};
  s.sender_id = sender;
  if (opt.count("--sniff-nonce")) {
    const auto nonce = sniff_nonce(lcm, opt["--channel"], sender);
    if (!nonce) {
      fmt::print(stderr, "safety_forge: no state of session {} on {} within 5 s\n", sender,
                 opt["--channel"]);
      return 4;
    }
    s.session_nonce = *nonce;
  }
  s.last_command_seq = -1;
  s.num_joints = n;
  for (int i = 0; i < n; ++i) s.joint_names.push_back(fmt::format("joint{}", i + 1));
  for (auto* v : {&s.q, &s.qd, &s.motor_q, &s.motor_qd, &s.tau_measured, &s.tau_applied,
                  &s.voltage_applied, &s.motor_current})
    v->assign(static_cast<std::size_t>(n), 0.0);
  s.joint_flags.assign(static_cast<std::size_t>(n), 0);
  for (long k = 0; k < count; ++k) {
    s.seq = seq + k;
    s.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                  std::chrono::system_clock::now().time_since_epoch())
                  .count();  // a plausible stamp: a realtime plant's wall time
    s.sim_utime = 0;
    if (lcm.publish(opt["--channel"], &s) != 0) {
      fmt::print(stderr, "safety_forge: publish on {} failed\n", opt["--channel"]);
      return 3;
    }
  }
  fmt::print("safety_forge: {} state(s) of session {} from seq {} on {}\n", count, sender, seq,
             opt["--channel"]);
  return 0;
}
