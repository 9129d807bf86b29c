// bus_roundtrip: the round trip state -> command -> state side over loopback multicast, through
// LCM and through plain POSIX UDP sockets with the same datagram sizes, plus the report that
// bench/bus_bench.sh prints from the result lines of a run. Run it only inside a network
// namespace whose only interface is lo (bus_bench.sh makes one); it refuses to run beside any
// other interface that is up.
//
//   bus_roundtrip lcm-ping --lcm-url URL --label lcm_controller   the state side: publishes a
//       7-DOF arm_state_t, waits for the arm_command_t answering it (arm-controller or lcm-echo)
//   bus_roundtrip lcm-echo --lcm-url URL       answers every state with one command, nothing else
//   bus_roundtrip udp-ping / udp-echo          the same exchange on raw sockets
//   bus_roundtrip report FILE                  the tables from the RESULT lines in FILE
//
// What a round trip is: on the state side, from just before encoding state k to just after
// decoding the command that answers k (LCM), or from just before copying the state-sized payload
// into the send buffer to the return of recv() of the command-sized answer (raw UDP).
#include <arpa/inet.h>
#include <fmt/format.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "arm/messages/decode.hpp"
#include "arm/model/loaders.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "bus_stats.hpp"

namespace {

using arm::bench::ResultLine;
using arm_msgs::arm_command_t;
using arm_msgs::arm_state_t;
using Clock = std::chrono::steady_clock;

constexpr std::int64_t kStateSession = 7001;    // the state side's sender_id
constexpr std::int64_t kStateNonce = 7002;      // its session_nonce
constexpr std::int64_t kCommandSession = 7002;  // lcm-echo's and udp-echo's
constexpr int kLcmShortHeader = 8;              // LCM's short-datagram header: magic, seqno

struct BenchError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::int64_t wall_utime() {  // [us] realtime clock, the clock of SO_TIMESTAMP
  timeval tv{};
  gettimeofday(&tv, nullptr);
  return static_cast<std::int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
}

// Refuses to put a datagram on any interface but loopback: every interface that is up must be
// a loopback one, which is what a fresh network namespace with only lo looks like.
void require_loopback_only(const std::string& what) {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0)
    throw BenchError(fmt::format("cannot list network interfaces: {}", std::strerror(errno)));
  std::string outside;
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if ((a->ifa_flags & IFF_UP) != 0 && (a->ifa_flags & IFF_LOOPBACK) == 0) {
      outside = a->ifa_name;
      break;
    }
  }
  freeifaddrs(list);
  if (!outside.empty()) {
    throw BenchError(
        fmt::format("interface '{}' is up, so {} could leave this machine; run it inside a network "
                    "namespace that has only lo (bench/bus_bench.sh makes one)",
                    outside, what));
  }
}

// The messages of one round trip, built as the nodes build them for `robot`: the state arm-plant
// publishes (every per-joint array filled, the joint names of the robot) and the command
// arm-controller answers with (its node and law names), so the sizes on the wire are the real
// ones.
struct Payloads {
  arm_state_t state;
  arm_command_t command{};
  std::string state_channel, command_channel;
  int state_datagram = 0, command_datagram = 0;  // [B] one LCM datagram each
};

Payloads make_payloads(const std::string& robot_name, const std::string& prefix) {
  const arm::model::RobotDescription robot =
      arm::model::load_robot(robot_name, arm::model::robot_search_path(""));
  const int n = robot.model.dof();
  const auto un = static_cast<std::size_t>(n);
  Payloads p;
  p.state_channel = prefix + "/ARM_STATE";
  p.command_channel = prefix + "/ARM_COMMAND";
  arm_state_t& s = p.state;
  s.utime = 0;
  s.sender_id = kStateSession;
  s.session_nonce = kStateNonce;
  s.seq = 0;
  s.sim_utime = 0;
  s.step_count = 0;
  s.last_command_seq = -1;
  s.last_command_sender_id = 0;
  s.applied_mode = arm_command_t::MODE_TORQUE;
  s.arm_flags = arm_state_t::ARM_FLAG_LOCKSTEP;
  s.num_commands_applied = 0;
  s.num_commands_refused = 0;
  s.num_watchdog_trips = 0;
  s.num_joints = n;
  for (int i = 0; i < n; ++i) {
    const arm::model::Joint& j = robot.model.bodies[i].joint;
    s.joint_names.push_back(j.name);
    const double q = std::clamp(0.0, j.lower, j.upper);  // where arm-plant starts
    s.q.push_back(q);
    s.qd.push_back(0.0);
    s.motor_q.push_back(q);
    s.motor_qd.push_back(0.0);
    s.tau_measured.push_back(0.0);
    s.tau_applied.push_back(0.0);
    s.voltage_applied.push_back(0.0);
    s.motor_current.push_back(0.0);
    s.joint_flags.push_back(0);
  }
  arm_command_t& c = p.command;
  c.utime = 0;
  c.sender_id = kCommandSession;
  c.seq = 0;
  c.state_seq = 0;
  c.state_sender_id = kStateSession;
  c.state_nonce = kStateNonce;
  c.armed = 1;
  c.mode = arm_command_t::MODE_TORQUE;
  c.controller_name = "arm-controller";
  c.law_name = "computed_torque";
  c.num_joints = n;
  c.value.assign(un, 0.0);
  p.state_datagram =
      kLcmShortHeader + static_cast<int>(p.state_channel.size()) + 1 + s.getEncodedSize();
  p.command_datagram =
      kLcmShortHeader + static_cast<int>(p.command_channel.size()) + 1 + c.getEncodedSize();
  return p;
}

struct PingOptions {
  std::string label = "run";
  std::string robot = "panda";
  std::string prefix = "bench";
  int count = 20000;
  int warmup = 2000;
  double timeout = 0.5;  // [s] per round trip, then it counts as lost and the next one starts
};

// The samples of a ping run and its result line.
struct PingRecord {
  std::vector<double> rtt_us;  // [us] one per answered round trip after the warm-up
  std::vector<double> rx_us;   // [us] receive stamp -> the answer in our hands (see report())
  int lost = 0;

  ResultLine result(const PingOptions& o, const Payloads& p) const {
    const arm::bench::Summary r = arm::bench::summarize(rtt_us);
    const arm::bench::Summary x = arm::bench::summarize(rx_us);
    return ResultLine{"rtt/" + o.label,
                      {{"n", static_cast<double>(r.count)},
                       {"min", r.min},
                       {"median", r.median},
                       {"p90", r.p90},
                       {"p99", r.p99},
                       {"max", r.max},
                       {"lost", lost},
                       {"rx_median", x.median},
                       {"state_bytes", p.state_datagram},
                       {"command_bytes", p.command_datagram}}};
  }
};

void progress(const PingOptions& o, int done, int total) {
  if (total >= 4 && done % (total / 4) == 0 && done > 0)
    fmt::print(stderr, "  {}: {}/{} round trips\n", o.label, done, total);
}

// ---------------------------------------------------------------------------------------------
// LCM

enum class LcmWait { kPoll, kHandleTimeout };

class LcmPing {
 public:
  LcmPing(lcm::LCM& lcm, Payloads& p, LcmWait wait) : lcm_(lcm), p_(p), wait_(wait) {
    lcm_.subscribe(p_.command_channel, &LcmPing::on_command, this);
  }

  PingRecord run(const PingOptions& o) {
    PingRecord rec;
    rec.rtt_us.reserve(static_cast<std::size_t>(o.count));
    rec.rx_us.reserve(static_cast<std::size_t>(o.count));
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(p_.state.getEncodedSize()));
    const int total = o.warmup + o.count;
    for (int k = 0; k < total;) {
      arm_state_t& s = p_.state;
      const Clock::time_point t0 = Clock::now();
      s.seq = seq_;
      s.utime = seq_ * 1000;  // 1 ms of sim time per state, as the plant stamps in lockstep
      s.sim_utime = s.utime;
      s.step_count = seq_;
      const int size = s.encode(buf.data(), 0, static_cast<int>(buf.size()));
      if (size != static_cast<int>(buf.size()) ||
          lcm_.publish(p_.state_channel, buf.data(), static_cast<unsigned int>(size)) != 0) {
        throw BenchError("lcm publish of the state failed; check --lcm-url and the namespace");
      }
      answered_ = false;
      if (!wait_for_answer(t0, o.timeout)) {
        ++rec.lost;
        if (rec.lost > 100)
          throw BenchError(fmt::format(
              "{}: over 100 round trips unanswered within {} s; is the answering side running "
              "on {}?",
              o.label, o.timeout, p_.state_channel));
        ++seq_;
        continue;
      }
      const double rtt = std::chrono::duration<double, std::micro>(answer_time_ - t0).count();
      ++seq_;
      ++k;
      if (k > o.warmup) {
        rec.rtt_us.push_back(rtt);
        rec.rx_us.push_back(rx_us_);
        progress(o, k - o.warmup, o.count);
      }
    }
    return rec;
  }

 private:
  bool wait_for_answer(Clock::time_point t0, double timeout) {
    const int fd = lcm_.getFileno();
    while (!answered_) {
      const double remaining = timeout - seconds_since(t0);
      if (remaining <= 0.0) return false;
      if (wait_ == LcmWait::kPoll) {  // what arm-plant does: ppoll on LCM's fd, then handle
        timespec ts{};
        ts.tv_sec = static_cast<time_t>(remaining);
        ts.tv_nsec = static_cast<long>((remaining - static_cast<double>(ts.tv_sec)) * 1e9);
        pollfd pfd{fd, POLLIN, 0};
        const int r = ppoll(&pfd, 1, &ts, nullptr);
        if (r < 0 && errno != EINTR)
          throw BenchError(fmt::format("ppoll on the LCM fd failed: {}", std::strerror(errno)));
        if (r > 0 && lcm_.handleTimeout(0) < 0) throw BenchError("lcm handle failed");
      } else {  // what arm-controller does: handleTimeout (select on the fd, then handle)
        const int ms = std::max(1, static_cast<int>(remaining * 1000.0));
        if (lcm_.handleTimeout(ms) < 0) throw BenchError("lcm handleTimeout failed");
      }
    }
    return true;
  }

  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    const auto c =
        arm::messages::decode<arm_command_t>(rbuf->data, static_cast<int>(rbuf->data_size));
    if (!c || c->state_sender_id != kStateSession || c->state_seq != seq_) return;
    answer_time_ = Clock::now();
    rx_us_ = static_cast<double>(wall_utime() - rbuf->recv_utime);
    answered_ = true;
  }

  lcm::LCM& lcm_;
  Payloads& p_;
  LcmWait wait_;
  std::int64_t seq_ = 0;
  bool answered_ = false;
  Clock::time_point answer_time_;
  double rx_us_ = 0.0;
};

// Answers each new state with one command computed from nothing: the bus path of arm-controller
// (raw subscribe, decode, encode, publish, handleTimeout) without its law, Lyapunov report and
// status.
class LcmEcho {
 public:
  LcmEcho(lcm::LCM& lcm, Payloads& p) : lcm_(lcm), p_(p) {
    lcm_.subscribe(p_.state_channel, &LcmEcho::on_state, this);
    buf_.resize(static_cast<std::size_t>(p_.command.getEncodedSize()));
  }
  std::int64_t answered() const { return answered_; }

 private:
  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    const auto s =
        arm::messages::decode<arm_state_t>(rbuf->data, static_cast<int>(rbuf->data_size));
    if (!s) return;
    arm_command_t& c = p_.command;
    c.utime = s->utime;
    c.seq = answered_;
    c.state_seq = s->seq;
    c.state_sender_id = s->sender_id;
    c.state_nonce = s->session_nonce;
    c.num_joints = s->num_joints;
    c.value.assign(s->q.begin(), s->q.end());  // any n numbers; the size is what matters
    const int size = c.getEncodedSize();
    buf_.resize(static_cast<std::size_t>(size));
    c.encode(buf_.data(), 0, size);
    lcm_.publish(p_.command_channel, buf_.data(), static_cast<unsigned int>(size));
    ++answered_;
  }

  lcm::LCM& lcm_;
  Payloads& p_;
  std::vector<std::uint8_t> buf_;
  std::int64_t answered_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Raw UDP: the sockets LCM's udpm provider opens (lcm_udpm.c, LCM 1.3.1), without its receive
// thread. A receive socket bound to group:port (SO_REUSEADDR, SO_TIMESTAMP, joined to the group)
// and a send socket (IP_MULTICAST_TTL 0, IP_MULTICAST_LOOP on) that sendmsg()s to group:port.
// As on LCM, each side also receives its own datagrams and skips them.

constexpr std::uint32_t kTagPing = 0x50494e47;  // "PING": a state-sized datagram
constexpr std::uint32_t kTagPong = 0x504f4e47;  // "PONG": a command-sized answer

class UdpPeer {
 public:
  UdpPeer(const std::string& group, int port) {
    if (inet_aton(group.c_str(), &group_) == 0 || !IN_MULTICAST(ntohl(group_.s_addr)))
      throw BenchError(fmt::format("--group '{}' is not an IPv4 multicast address", group));
    if (port <= 0 || port > 65535)
      throw BenchError(fmt::format("--port {} is not in 1..65535", port));
    dest_.sin_family = AF_INET;
    dest_.sin_addr = group_;
    dest_.sin_port = htons(static_cast<std::uint16_t>(port));

    recv_fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    send_fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    if (recv_fd_ < 0 || send_fd_ < 0) fail("socket");
    const int one = 1;
    if (setsockopt(recv_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) < 0) fail("SO_REUSEADDR");
    if (setsockopt(recv_fd_, SOL_SOCKET, SO_TIMESTAMP, &one, sizeof(one)) < 0) fail("SO_TIMESTAMP");
    if (bind(recv_fd_, reinterpret_cast<const sockaddr*>(&dest_), sizeof(dest_)) < 0) fail("bind");
    ip_mreq mreq{};
    mreq.imr_multiaddr = group_;
    mreq.imr_interface.s_addr = htonl(INADDR_ANY);
    if (setsockopt(recv_fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof(mreq)) < 0)
      fail("IP_ADD_MEMBERSHIP");
    const unsigned char ttl = 0;  // never past this host
    if (setsockopt(send_fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof(ttl)) < 0)
      fail("IP_MULTICAST_TTL");
    const unsigned int loop = 1;
    if (setsockopt(send_fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof(loop)) < 0)
      fail("IP_MULTICAST_LOOP");
    in_addr lo{};
    lo.s_addr = htonl(INADDR_LOOPBACK);
    if (setsockopt(send_fd_, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof(lo)) < 0)
      fail("IP_MULTICAST_IF lo");
    rx_.resize(65536);
  }
  ~UdpPeer() {
    if (recv_fd_ >= 0) close(recv_fd_);
    if (send_fd_ >= 0) close(send_fd_);
  }
  UdpPeer(const UdpPeer&) = delete;
  UdpPeer& operator=(const UdpPeer&) = delete;

  void send(const std::vector<std::uint8_t>& datagram) {
    const ssize_t r = sendto(send_fd_, datagram.data(), datagram.size(), 0,
                             reinterpret_cast<const sockaddr*>(&dest_), sizeof(dest_));
    if (r != static_cast<ssize_t>(datagram.size())) fail("sendto");
  }

  /// Waits (poll, then recvmsg) until a datagram arrives or `timeout` [s] passes. Returns its
  /// size (0 on timeout); `rx_us` gets kernel stamp -> now.
  std::size_t receive(double timeout, double& rx_us) {
    pollfd pfd{recv_fd_, POLLIN, 0};
    const int r = poll(&pfd, 1, std::max(1, static_cast<int>(timeout * 1000.0)));
    if (r < 0) {
      if (errno == EINTR) return 0;
      fail("poll");
    }
    if (r == 0) return 0;
    iovec vec{rx_.data(), rx_.size()};
    alignas(cmsghdr) char control[64];
    msghdr msg{};
    msg.msg_iov = &vec;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t n = recvmsg(recv_fd_, &msg, 0);
    if (n < 0) fail("recvmsg");
    const std::int64_t now = wall_utime();
    rx_us = 0.0;
    for (cmsghdr* cm = CMSG_FIRSTHDR(&msg); cm != nullptr; cm = CMSG_NXTHDR(&msg, cm)) {
      if (cm->cmsg_level == SOL_SOCKET && cm->cmsg_type == SCM_TIMESTAMP) {
        timeval tv{};
        std::memcpy(&tv, CMSG_DATA(cm), sizeof(tv));
        rx_us = static_cast<double>(now -
                                    (static_cast<std::int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec));
      }
    }
    return static_cast<std::size_t>(n);
  }
  [[nodiscard]] const std::vector<std::uint8_t>& last() const { return rx_; }

 private:
  [[noreturn]] static void fail(const char* what) {
    throw BenchError(fmt::format("raw UDP: {} failed: {}", what, std::strerror(errno)));
  }
  in_addr group_{};
  sockaddr_in dest_{};
  int recv_fd_ = -1, send_fd_ = -1;
  std::vector<std::uint8_t> rx_;
};

std::vector<std::uint8_t> filler(int size, const std::vector<std::uint8_t>& content) {
  std::vector<std::uint8_t> d(static_cast<std::size_t>(size), 0);
  std::memcpy(d.data(), content.data(), std::min(d.size(), content.size()));
  return d;
}

void put_header(std::vector<std::uint8_t>& d, std::uint32_t tag, std::int64_t seq) {
  std::memcpy(d.data(), &tag, sizeof(tag));
  std::memcpy(d.data() + sizeof(tag), &seq, sizeof(seq));
}

bool has_header(const std::vector<std::uint8_t>& d, std::size_t size, std::uint32_t tag,
                std::int64_t* seq) {
  if (size < sizeof(tag) + sizeof(*seq)) return false;
  std::uint32_t t = 0;
  std::memcpy(&t, d.data(), sizeof(t));
  if (t != tag) return false;
  std::memcpy(seq, d.data() + sizeof(t), sizeof(*seq));
  return true;
}

std::vector<std::uint8_t> encoded(const arm_state_t& s) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(s.getEncodedSize()));
  s.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}
std::vector<std::uint8_t> encoded(const arm_command_t& c) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(c.getEncodedSize()));
  c.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

PingRecord udp_ping(UdpPeer& udp, const Payloads& p, const PingOptions& o) {
  PingRecord rec;
  rec.rtt_us.reserve(static_cast<std::size_t>(o.count));
  rec.rx_us.reserve(static_cast<std::size_t>(o.count));
  const std::vector<std::uint8_t> content = encoded(p.state);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(p.state_datagram));
  const int total = o.warmup + o.count;
  std::int64_t seq = 0;
  for (int k = 0; k < total;) {
    const Clock::time_point t0 = Clock::now();
    std::memcpy(out.data(), content.data(), std::min(out.size(), content.size()));
    put_header(out, kTagPing, seq);
    udp.send(out);
    bool answered = false;
    double rx = 0.0;
    while (!answered) {
      const double remaining = o.timeout - seconds_since(t0);
      if (remaining <= 0.0) break;
      const std::size_t n = udp.receive(remaining, rx);
      std::int64_t got = -1;
      if (n > 0 && has_header(udp.last(), n, kTagPong, &got) && got == seq) answered = true;
    }
    const double rtt = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    ++seq;
    if (!answered) {
      if (++rec.lost > 100)
        throw BenchError(
            fmt::format("{}: over 100 round trips unanswered; is udp-echo running?", o.label));
      continue;
    }
    ++k;
    if (k > o.warmup) {
      rec.rtt_us.push_back(rtt);
      rec.rx_us.push_back(rx);
      progress(o, k - o.warmup, o.count);
    }
  }
  return rec;
}

volatile std::sig_atomic_t g_stop = 0;

int udp_echo(UdpPeer& udp, const Payloads& p) {
  std::vector<std::uint8_t> out = filler(p.command_datagram, encoded(p.command));
  std::int64_t answered = 0;
  double rx = 0.0;
  while (g_stop == 0) {
    const std::size_t n = udp.receive(0.02, rx);
    std::int64_t seq = -1;
    if (n > 0 && has_header(udp.last(), n, kTagPing, &seq)) {
      put_header(out, kTagPong, seq);
      udp.send(out);
      ++answered;
    }
  }
  fmt::print(stderr, "udp-echo: answered {} pings\n", answered);
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Report

struct Row {
  std::vector<ResultLine> reps;
  [[nodiscard]] std::vector<double> all(const std::string& name) const {
    std::vector<double> v;
    for (const auto& r : reps) {
      if (auto x = r.get(name)) v.push_back(*x);
    }
    return v;
  }
  [[nodiscard]] double med(const std::string& name) const { return arm::bench::median(all(name)); }
};

std::string spread(const std::vector<double>& v, int digits) {
  if (v.empty()) return "-";
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  if (v.size() == 1) return fmt::format("{:.{}f}", *lo, digits);
  return fmt::format("{:.{}f} ({:.{}f}-{:.{}f})", arm::bench::median(v), digits, *lo, digits, *hi,
                     digits);
}

// Per-repetition ratios a_i / b_i (repetition i of both rows ran back to back).
std::vector<double> ratios(const Row& a, const Row& b, const std::string& name) {
  const std::vector<double> x = a.all(name), y = b.all(name);
  std::vector<double> r;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (y[i] > 0.0) r.push_back(x[i] / y[i]);
  }
  return r;
}

int report(const std::string& file) {
  std::ifstream in(file);
  if (!in)
    throw BenchError(
        fmt::format("cannot read '{}'; pass the results file bus_bench.sh wrote", file));
  std::map<std::string, Row> rows;
  std::vector<std::string> order;
  std::string line;
  while (std::getline(in, line)) {
    auto r = ResultLine::parse(line);
    if (!r) continue;
    if (!rows.contains(r->key)) order.push_back(r->key);
    rows[r->key].reps.push_back(*r);
  }
  if (rows.empty()) throw BenchError(fmt::format("no RESULT lines in '{}'", file));

  const std::map<std::string, std::string> names = {
      {"rtt/raw_udp", "raw UDP ping-pong (POSIX sockets, poll + recvmsg)"},
      {"rtt/lcm_echo", "LCM, lcm-echo process (subscribe, decode, encode, publish)"},
      {"rtt/lcm_controller", "LCM, real arm-controller (computed_torque)"},
      {"rtt/lcm_echo_handle", "LCM, lcm-echo, state side waits in handleTimeout"},
      {"rtt/lcm_controller_handle", "LCM, arm-controller, state side waits in handleTimeout"},
      {"cycles/udpm_rigid", "two processes, udpm:// (arm-plant + arm-controller)"},
      {"cycles/memq_rigid", "one process, memq:// (PlantNode + ControllerNode)"},
      {"cycles/udpm_default", "two processes, udpm:// (arm-plant + arm-controller)"},
      {"cycles/memq_default", "one process, memq:// (PlantNode + ControllerNode)"}};
  auto name_of = [&](const std::string& key) {
    const auto it = names.find(key);
    return it != names.end() ? it->second : key;
  };

  const auto raw = rows.find("rtt/raw_udp");
  bool any_rtt = false;
  for (const auto& key : order) any_rtt = any_rtt || key.rfind("rtt/", 0) == 0;
  if (any_rtt) {
    const Row& first = rows[order.front()];
    fmt::print(
        "\nRound trip state -> command -> state side, 7-DOF Panda, two processes on loopback "
        "multicast in a network namespace\n(datagrams: state {} B, command {} B; {} round trips "
        "per repetition after warm-up, {} repetitions; [us], median over repetitions "
        "(min-max))\n\n",
        first.med("state_bytes"), first.med("command_bytes"), first.med("n"), first.reps.size());
    fmt::print(
        "| path | median [us] | p99 [us] | median / raw | p99 / raw | last hop [us] | lost |\n");
    fmt::print("|---|---:|---:|---:|---:|---:|---:|\n");
    for (const auto& key : order) {
      if (key.rfind("rtt/", 0) != 0) continue;
      const Row& r = rows[key];
      std::string rm = "-", rp = "-";
      if (raw != rows.end()) {
        rm = spread(ratios(r, raw->second, "median"), 2);
        rp = spread(ratios(r, raw->second, "p99"), 2);
      }
      double lost = 0.0;
      for (double x : r.all("lost")) lost += x;
      fmt::print("| {} | {} | {} | {} | {} | {:.0f} | {:.0f} |\n", name_of(key),
                 spread(r.all("median"), 1), spread(r.all("p99"), 1), rm, rp, r.med("rx_median"),
                 lost);
    }
    fmt::print(
        "\nlast hop: median time from a receive stamp to the answer in the state side's hands. Raw "
        "UDP: the kernel's stamp (SO_TIMESTAMP) to recvmsg() returning, the wake-up of the "
        "process.\nLCM: ReceiveBuffer::recv_utime to the handler. LCM 1.3.1 takes the kernel's "
        "stamp only into a fresh receive buffer (lcm_udpm.c never clears recv_utime when it "
        "reuses one) and otherwise stamps in its receive thread after recvmsg(), so this is the "
        "hop from LCM's receive thread through its notify pipe to the handler.\nTargets: median <= "
        "1.5 x raw UDP, p99 <= 3 x raw UDP.\n");
    // The repetition in which raw UDP was fastest is the one the other load on the machine
    // disturbed least; its ratios are printed too, since load slows raw UDP more than LCM.
    std::size_t quiet = 0;
    if (raw != rows.end()) {
      const std::vector<double> m = raw->second.all("median");
      quiet = static_cast<std::size_t>(std::min_element(m.begin(), m.end()) - m.begin());
    }
    for (const char* key : {"rtt/lcm_controller", "rtt/lcm_echo"}) {
      const auto it = rows.find(key);
      if (it == rows.end() || raw == rows.end()) continue;
      const std::vector<double> rm = ratios(it->second, raw->second, "median");
      const std::vector<double> rq = ratios(it->second, raw->second, "p99");
      if (quiet < rm.size() && quiet < rq.size()) {
        fmt::print(
            "  {}: least disturbed repetition ({}, raw UDP median {:.1f} us): median ratio "
            "{:.2f} ({}), p99 ratio {:.2f} ({})\n",
            name_of(key), quiet + 1, raw->second.all("median")[quiet], rm[quiet],
            rm[quiet] <= 1.5 ? "target met" : "target NOT met", rq[quiet],
            rq[quiet] <= 3.0 ? "target met" : "target NOT met");
      }
      const double m = arm::bench::median(ratios(it->second, raw->second, "median"));
      const double q = arm::bench::median(ratios(it->second, raw->second, "p99"));
      fmt::print("  {}: over all repetitions: median ratio {:.2f} ({}), p99 ratio {:.2f} ({})\n",
                 name_of(key), m, m <= 1.5 ? "target met" : "target NOT met", q,
                 q <= 3.0 ? "target met" : "target NOT met");
    }
  }

  bool any_cycles = false;
  for (const auto& key : order) any_cycles = any_cycles || key.rfind("cycles/", 0) == 0;
  if (any_cycles) {
    fmt::print(
        "\nLockstep closed loop, 7-DOF Panda, computed_torque: cycles per second (states / wall "
        "time, start-up excluded), median over repetitions (min-max)\n\n");
    fmt::print("| plant | loop | cycles/s | us/cycle | vs memq | plant step [us] | re-sends |\n");
    fmt::print("|---|---|---:|---:|---:|---:|---:|\n");
    for (const char* plant : {"rigid", "default"}) {
      const auto memq = rows.find(fmt::format("cycles/memq_{}", plant));
      for (const char* loop : {"udpm", "memq"}) {
        const auto it = rows.find(fmt::format("cycles/{}_{}", loop, plant));
        if (it == rows.end()) continue;
        const Row& r = it->second;
        const std::string vs = memq != rows.end() ? spread(ratios(r, memq->second, "cps"), 2) : "-";
        const double step = memq != rows.end() ? memq->second.med("step_us") : std::nan("");
        double resends = 0.0;
        for (double x : r.all("resends")) resends += x;
        fmt::print("| {} | {} | {} | {:.1f} | {} | {:.1f} | {:.0f} |\n", plant, name_of(it->first),
                   spread(r.all("cps"), 0), 1e6 / r.med("cps"), vs, step, resends);
      }
    }
    fmt::print(
        "\nplant step: Plant::step alone in the same run (arm at rest, gravity held). Target: "
        ">= 10,000 cycles/s across two processes.\n");
    for (const char* plant : {"rigid", "default"}) {
      const auto it = rows.find(fmt::format("cycles/udpm_{}", plant));
      if (it == rows.end()) continue;
      const double cps = it->second.med("cps");
      const std::vector<double> all = it->second.all("cps");
      const double best = *std::max_element(all.begin(), all.end());
      fmt::print(
          "  {} plant, two processes: median {:.0f} cycles/s ({}), best repetition {:.0f} "
          "({})\n",
          plant, cps, cps >= 10000.0 ? "target met" : "target NOT met", best,
          best >= 10000.0 ? "target met" : "target NOT met");
    }
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------

int run(int argc, char** argv) {
  CLI::App app{
      "Round trip state -> command over loopback multicast: LCM (arm_msgs types) and raw UDP "
      "with the same datagram sizes. Run inside a network namespace with only lo "
      "(bench/bus_bench.sh)."};
  app.require_subcommand(1);
  PingOptions po;
  std::string url, group = "239.255.76.67", wait = "poll", file;
  int port = 7668;
  auto add_common = [&](CLI::App* sub) {
    sub->add_option("--robot", po.robot, "robot whose state and command sizes are used")
        ->capture_default_str();
    sub->add_option("--prefix", po.prefix, "channel prefix")->capture_default_str();
  };
  auto add_ping = [&](CLI::App* sub) {
    sub->add_option("--label", po.label, "name of the result line (rtt/<label>)");
    sub->add_option("--count", po.count, "round trips measured")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    sub->add_option("--warmup", po.warmup, "round trips first run and discarded")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    sub->add_option("--timeout", po.timeout, "[s] a round trip unanswered this long is lost")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
  };
  auto add_udp = [&](CLI::App* sub) {
    sub->add_option("--group", group, "IPv4 multicast group")->capture_default_str();
    sub->add_option("--port", port, "UDP port")->capture_default_str();
  };
  CLI::App* lping = app.add_subcommand("lcm-ping", "the state side over LCM");
  CLI::App* lecho = app.add_subcommand("lcm-echo", "answer states with commands over LCM");
  CLI::App* uping = app.add_subcommand("udp-ping", "the state side over raw UDP");
  CLI::App* uecho = app.add_subcommand("udp-echo", "answer pings over raw UDP");
  CLI::App* rep = app.add_subcommand("report", "print the tables from a results file");
  for (CLI::App* sub : {lping, lecho}) {
    sub->add_option("--lcm-url", url, "LCM URL, e.g. udpm://239.255.76.67:7667?ttl=0")->required();
    add_common(sub);
  }
  lping
      ->add_option("--wait", wait,
                   "poll: ppoll on LCM's fd, then handleTimeout(0), as arm-plant waits; "
                   "handle-timeout: handleTimeout(ms), as arm-controller waits")
      ->capture_default_str()
      ->check(CLI::IsMember({"poll", "handle-timeout"}));
  add_ping(lping);
  for (CLI::App* sub : {uping, uecho}) {
    add_common(sub);
    add_udp(sub);
  }
  add_ping(uping);
  rep->add_option("file", file, "results file (RESULT lines)")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    fmt::print(stderr, "bus_roundtrip: error: {} (bus_roundtrip --help shows the options)\n",
               e.what());
    return 2;
  }

  if (rep->parsed()) return report(file);

  std::signal(SIGTERM, [](int) { g_stop = 1; });
  std::signal(SIGINT, [](int) { g_stop = 1; });
  Payloads p = make_payloads(po.robot, po.prefix);
  if (lping->parsed() || lecho->parsed()) {
    if (url.rfind("udpm://", 0) == 0) require_loopback_only("udpm:// traffic");
    lcm::LCM lcm(url);
    if (!lcm.good())
      throw BenchError(
          fmt::format("cannot open LCM at '{}'; inside the namespace a multicast route is needed "
                      "(ip route add 224.0.0.0/4 dev lo)",
                      url));
    if (lping->parsed()) {
      LcmPing ping(lcm, p, wait == "poll" ? LcmWait::kPoll : LcmWait::kHandleTimeout);
      const PingRecord rec = ping.run(po);
      fmt::print("{}\n", rec.result(po, p).str());
      return 0;
    }
    LcmEcho echo(lcm, p);
    while (g_stop == 0) {
      if (lcm.handleTimeout(20) < 0) {
        if (g_stop != 0) break;
        throw BenchError("lcm handleTimeout failed");
      }
    }
    fmt::print(stderr, "lcm-echo: answered {} states\n", echo.answered());
    return 0;
  }
  require_loopback_only("raw UDP multicast");
  UdpPeer udp(group, port);
  if (uping->parsed()) {
    const PingRecord rec = udp_ping(udp, p, po);
    fmt::print("{}\n", rec.result(po, p).str());
    return 0;
  }
  return udp_echo(udp, p);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bus_roundtrip: error: {}\n", e.what());
  }
  return 3;
}
