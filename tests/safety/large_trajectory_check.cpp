// The witness of large_trajectory_resend_under_datagram_loss_test.sh: reads the arm-logger logs of
// both sides (A: the planner's, B: the controller's) and prints key=value lines for the test.
//   large_trajectory_check --prefix P --received B.lcm [--sent A.lcm] [--resend-period S]
// B: every ARM_REFERENCE the controller's side received (decoded per version: knots, bytes, LCM
// datagrams; all copies of a version must be byte-identical) and the last CONTROLLER_STATUS's
// active trajectory. A: every ARM_REFERENCE the planner sent (then each received copy is compared
// byte for byte with the sent payload of its version) and the PLAN_STATUS answers (the versions
// the planner published, and when: the status follows the publication in the same handler).
// Exit 0 when the logs could be read, 1 otherwise (the test judges the values).
#include <fmt/format.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "log_reader.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;

// reference_trajectory_t's wire layout: fingerprint, utime, sender_id, seq, trajectory_id (8 each),
// then version (int32, big endian).
std::optional<std::int32_t> version_of(const Bytes& b) {
  if (b.size() < 44) return std::nullopt;
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8U) | b[40 + static_cast<std::size_t>(i)];
  return static_cast<std::int32_t>(v);
}

// LCM 1.3.1 udpm: one datagram up to 65499 bytes of channel, NUL and payload, else fragments of
// 65487 (tools/arm_relay/fault_model.hpp, lcm_datagrams).
std::size_t datagrams(const std::string& channel, std::size_t size) {
  const std::size_t framed = channel.size() + 1 + size;
  return framed <= 65499 ? 1 : (framed + 65486) / 65487;
}

// Per channel: the last log time, the longest gap between two messages and when it ended [us].
using Gaps = std::map<std::string, std::tuple<std::int64_t, std::int64_t, std::int64_t>>;

struct Side {
  std::map<std::int32_t, Bytes> first;              // the first payload of each version
  std::map<std::int32_t, std::int64_t> first_time;  // [us] log time of its first copy
  std::map<std::int32_t, int> copies;
  int messages = 0;
  int inconsistent = 0;  // copies of a version that differ from its first copy
};

bool read_log(const std::string& path, const std::string& prefix, Side& refs,
              std::vector<std::pair<std::int64_t, arm_msgs::plan_status_t>>* plans,
              std::optional<arm_msgs::controller_status_t>* status,
              std::map<std::string, int>* refusals, Gaps* gaps) {
  // armlog's checked reader, as every log reader of the project: damage is an error, not an end.
  std::optional<arm::armlog::LogReader> log;
  try {
    log.emplace(path, /*skip_damaged=*/false);
  } catch (const arm::armlog::InputError& e) {
    std::fprintf(stderr, "large_trajectory_check: %s\n", e.what());
    return false;
  }
  const std::string ref = prefix + "/ARM_REFERENCE";
  struct View {
    std::string channel;
    const std::uint8_t* data = nullptr;
    int datalen = 0;
    std::int64_t timestamp = 0;
  } view;
  const View* ev = &view;
  arm::armlog::Event event;
  while (log->next(event)) {
    view = View{event.channel, event.data.data(), static_cast<int>(event.data.size()),
                event.timestamp};
    const auto* d = static_cast<const std::uint8_t*>(ev->data);
    if (ev->channel == ref) {
      Bytes b(d, d + ev->datalen);
      const auto v = version_of(b);
      if (!v) continue;
      ++refs.messages;
      ++refs.copies[*v];
      auto [it, fresh] = refs.first.try_emplace(*v, std::move(b));
      if (fresh) {
        refs.first_time[*v] = ev->timestamp;
      } else if (it->second.size() != static_cast<std::size_t>(ev->datalen) ||
                 std::memcmp(it->second.data(), d, it->second.size()) != 0) {
        ++refs.inconsistent;
      }
    } else if (plans && ev->channel == prefix + "/PLAN_STATUS") {
      arm_msgs::plan_status_t s;
      if (s.decode(ev->data, 0, ev->datalen) == ev->datalen && s.executed &&
          s.trajectory_version >= 0) {
        plans->emplace_back(ev->timestamp, s);
      }
    } else if (gaps &&
               (ev->channel == prefix + "/ARM_STATE" || ev->channel == prefix + "/ARM_COMMAND")) {
      auto& [last, worst, at] = (*gaps)[ev->channel];
      if (last != 0 && ev->timestamp - last > worst) {
        worst = ev->timestamp - last;
        at = ev->timestamp;
      }
      last = ev->timestamp;
    } else if (refusals && ev->channel == prefix + "/REFUSAL") {
      arm_msgs::refusal_t r;
      if (r.decode(ev->data, 0, ev->datalen) == ev->datalen) {
        if ((*refusals)[r.node_name] < 2) {
          fmt::print("refusal: {} on {}: {} {}\n", r.node_name, r.channel, r.field, r.reason);
        }
        ++(*refusals)[r.node_name];
      }
    } else if (status && ev->channel == prefix + "/CONTROLLER_STATUS") {
      arm_msgs::controller_status_t s;
      if (s.decode(ev->data, 0, ev->datalen) == ev->datalen) *status = s;
    }
  }
  for (const auto& d : log->damage()) {
    std::fprintf(stderr, "large_trajectory_check: %s\n", arm::armlog::describe(path, d).c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string prefix, received, sent;
  double resend_period = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--prefix") prefix = argv[i + 1];
    if (k == "--received") received = argv[i + 1];
    if (k == "--sent") sent = argv[i + 1];
    if (k == "--resend-period") resend_period = std::stod(argv[i + 1]);
  }
  if (prefix.empty() || received.empty()) {
    std::fprintf(stderr,
                 "usage: large_trajectory_check --prefix P --received B.lcm [--sent A.lcm] "
                 "[--resend-period S]\n");
    return 1;
  }
  Side b;
  std::optional<arm_msgs::controller_status_t> status;
  std::map<std::string, int> refusals;  // by node name
  Gaps gaps;
  if (!read_log(received, prefix, b, nullptr, &status, &refusals, &gaps)) return 1;
  for (const auto& [channel, g] : gaps) {
    const auto& [last, worst, at] = g;
    std::int64_t first_ref = b.first_time.empty() ? 0 : b.first_time.begin()->second;
    fmt::print("longest_gap {}: {:.1f} ms, ending {:.3f} s after the first ARM_REFERENCE\n",
               channel, static_cast<double>(worst) * 1e-3,
               static_cast<double>(at - first_ref) * 1e-6);
  }
  Side a;
  std::vector<std::pair<std::int64_t, arm_msgs::plan_status_t>> plans;
  if (!sent.empty() && !read_log(sent, prefix, a, &plans, nullptr, nullptr, nullptr)) return 1;
  const std::string ref = prefix + "/ARM_REFERENCE";
  fmt::print("received_messages={}\nreceived_versions={}\nreceived_inconsistent={}\n", b.messages,
             b.first.size(), b.inconsistent);
  int min_knots = -1;
  for (const auto& [v, bytes] : b.first) {
    arm_msgs::reference_trajectory_t t;
    const int used = t.decode(bytes.data(), 0, static_cast<int>(bytes.size()));
    const bool whole = used == static_cast<int>(bytes.size());
    if (whole && (min_knots < 0 || t.num_knots < min_knots)) min_knots = t.num_knots;
    fmt::print("received_v{}: {} copies, {} bytes, {} LCM datagrams, {} knots, decodes {}\n", v,
               b.copies[v], bytes.size(), datagrams(ref, bytes.size()), whole ? t.num_knots : -1,
               whole ? "whole" : "FAILED");
  }
  fmt::print("received_min_knots={}\n", min_knots);
  if (b.first.empty())
    fmt::print("received_latest_version=-1\n");
  else
    fmt::print("received_latest_version={}\n", b.first.rbegin()->first);
  // The controller's refusals (of the trajectory, say) and the plant's (late commands after a
  // watchdog fallback: the loop stalled while a large message went through).
  fmt::print("controller_refusals={}\nplant_refusals={}\n", refusals["arm-controller"],
             refusals["arm-plant"]);
  fmt::print("final_status_trajectory_id={}\nfinal_status_version={}\n",
             status ? status->active_trajectory_id : -1,
             status ? status->active_trajectory_version : -1);
  if (sent.empty()) return 0;
  int mismatched = 0, unmatched = 0;
  for (const auto& [v, bytes] : b.first) {
    auto it = a.first.find(v);
    if (it == a.first.end())
      ++unmatched;
    else if (it->second != bytes)
      ++mismatched;
  }
  if (a.messages > 0) {  // the sent side logged ARM_REFERENCE too
    fmt::print("sent_messages={}\nsent_versions={}\nsent_inconsistent={}\n", a.messages,
               a.first.size(), a.inconsistent);
    fmt::print("received_not_identical_to_sent={}\nreceived_never_sent={}\n", mismatched,
               unmatched);
  }
  std::int32_t latest = -1;
  std::int64_t published = 0;
  for (const auto& [t, s] : plans) {
    fmt::print("planned_v{}: request {}, duration {:.3f} s\n", s.trajectory_version, s.request_id,
               s.trajectory_duration);
    if (s.trajectory_version > latest) {
      latest = s.trajectory_version;
      published = t;
    }
  }
  fmt::print("planned_versions={}\nlatest_planned_version={}\n", plans.size(), latest);
  if (latest >= 0 && b.first_time.count(latest) != 0 && resend_period > 0.0) {
    const double wait = static_cast<double>(b.first_time[latest] - published) * 1e-6;
    // Copies the planner had sent when the first whole one arrived: the publication and one
    // re-send every resend_period of state time (realtime: wall time) since.
    fmt::print("latest_arrived_after={:.3f}\nlatest_copies_sent_until_arrival={}\n", wait,
               1 + static_cast<int>(wait / resend_period));
  }
  return 0;
}
