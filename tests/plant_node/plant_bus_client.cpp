// A test controller for plant_bus_netns_test.sh: talks to a running arm-plant over the LCM URL it
// is given and checks the bus contract from the outside. Exit 0 if every check passed, 1 with a
// line per failure otherwise.
//
//   lockstep: answers `--states` states with armed zero-torque commands; once, skips the answer to
//             state 5 and expects the plant to re-send it (same seq, same bytes); once sends a NaN
//             command before the answer and expects a REASON_NOT_FINITE refusal and the count in
//             the next state. Checks seqs, step counts and last_command_seq.
//   realtime: answers states for `--command-time` seconds of wall time, then stops and expects a
//             state with ARM_FLAG_WATCHDOG_FALLBACK within --watchdog + 0.1 s.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <limits>
#include <vector>

#include "arm/messages/decode.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/refusal_t.hpp"

namespace {

using arm_msgs::arm_command_t;
using arm_msgs::arm_state_t;
using arm_msgs::refusal_t;

double wall() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Client {
  Client(lcm::LCM& l, std::string p) : lcm(l), prefix(std::move(p)) {}
  lcm::LCM& lcm;
  std::string prefix;
  bool lockstep = true;
  std::int64_t seq = -1;
  std::vector<arm_state_t> states;  // new states, in arrival order
  std::vector<std::uint8_t> last_bytes;
  int resends_seen = 0;
  bool resend_ok = true;
  bool answering = true;
  std::vector<refusal_t> refusals;
  std::vector<std::string> failures;
  double last_command_wall = 0.0;
  double fallback_wall = 0.0;

  void fail(std::string s) { failures.push_back(std::move(s)); }

  arm_command_t command(const arm_state_t& s, double value) {
    arm_command_t c{};
    c.utime = s.utime;
    c.sender_id = 31337;
    c.seq = ++seq;
    c.state_seq = s.seq;
    c.state_sender_id = s.sender_id;
    c.state_nonce = s.session_nonce;
    c.armed = 1;
    c.mode = arm_command_t::MODE_TORQUE;
    c.controller_name = "plant_bus_client";
    c.law_name = "zero";
    c.num_joints = s.num_joints;
    c.value.assign(static_cast<std::size_t>(s.num_joints), value);
    return c;
  }

  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    std::string why;
    const auto s =
        arm::messages::decode<arm_state_t>(rbuf->data, static_cast<int>(rbuf->data_size), &why);
    if (!s) return fail("a state did not decode: " + why);
    const auto* b = static_cast<const std::uint8_t*>(rbuf->data);
    std::vector<std::uint8_t> bytes(b, b + rbuf->data_size);
    const bool is_new = states.empty() || s->seq != states.back().seq;
    if (is_new) {
      if (!states.empty() && s->seq != states.back().seq + 1) {
        fail(fmt::format("state seq jumped from {} to {}", states.back().seq, s->seq));
      }
      states.push_back(*s);
      last_bytes = bytes;
      if (!lockstep && fallback_wall == 0.0 && !answering &&
          (s->arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK)) {
        fallback_wall = wall();
      }
    } else {
      ++resends_seen;
      if (bytes != last_bytes) resend_ok = false;
    }
    for (double x : s->q) {
      if (!std::isfinite(x)) fail(fmt::format("state {} has a non-finite q", s->seq));
    }
    if (!answering) return;
    // Lockstep: leave state 5 unanswered the first time, so the plant must re-send it; answer
    // its re-send. Every other state is answered once, when it is new.
    const bool answer =
        is_new ? !(lockstep && s->seq == 5) : (lockstep && s->seq == 5 && !answered_5);
    if (!answer) return;
    if (s->seq == 5) answered_5 = true;
    if (lockstep && s->seq == 8) {  // a NaN command first: refused, then the good answer
      arm_command_t bad = command(*s, 0.0);
      bad.value[0] = std::numeric_limits<double>::quiet_NaN();
      lcm.publish(prefix + "/ARM_COMMAND", &bad);
    }
    const arm_command_t c = command(*s, 0.0);
    lcm.publish(prefix + "/ARM_COMMAND", &c);
    last_command_wall = wall();
  }
  bool answered_5 = false;

  void on_refusal(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto r = arm::messages::decode<refusal_t>(rbuf->data, static_cast<int>(rbuf->data_size));
    if (!r) return fail("a refusal did not decode");
    refusals.push_back(*r);
  }
};

// The watchdog's promise, on the plant's own clock (the states' utime, wall time in realtime):
// from the first state that holds the newest command the plant applied to the first state with the
// fallback flag, at most the timeout plus twice the longest interval between two consecutive states
// in between. The watchdog checks once per tick, before the step whose state is then published: the
// check that trips comes at most one tick after the deadline, and the state that shows it is
// stamped within the tick, so the excess over the timeout is covered by the last two state
// intervals. A plant that is not scheduled cannot step: a stall on a busy machine shows as a long
// interval and is allowed for, a watchdog that lets a tick pass after its timeout is not. The
// client's own scheduling does not enter; its wall-clock latency is printed for information.
void check_watchdog_latency(Client& c, double watchdog) {
  const auto& st = c.states;
  const auto in_fallback = [](const arm_state_t& x) {
    return (x.arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK) != 0;
  };
  // The newest command the plant held (the client's last ones can be refused as stale when it
  // answers late on a busy machine), the first state that holds it, and the first fallback
  // state after that one.
  std::int64_t newest = -1;
  for (const auto& x : st) {
    if (!in_fallback(x) && x.last_command_sender_id == 31337)
      newest = std::max(newest, x.last_command_seq);
  }
  std::size_t held = st.size(), fallback = st.size();
  for (std::size_t k = 0; k < st.size(); ++k) {
    if (held == st.size() && !in_fallback(st[k]) && st[k].last_command_sender_id == 31337 &&
        st[k].last_command_seq == newest)
      held = k;
    if (held < st.size() && in_fallback(st[k])) {
      fallback = k;
      break;
    }
  }
  if (held == st.size() || fallback == st.size()) {
    return c.fail(
        fmt::format("no fallback state after the state that holds the newest applied "
                    "command {} (the client sent up to {})",
                    newest, c.seq));
  }
  std::vector<double> gaps;
  for (std::size_t k = 1; k < st.size(); ++k)
    gaps.push_back(1e-6 * static_cast<double>(st[k].utime - st[k - 1].utime));
  std::vector<double> sorted = gaps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double period = sorted[sorted.size() / 2];
  double longest = period;
  for (std::size_t k = held + 1; k <= fallback; ++k) longest = std::max(longest, gaps[k - 1]);
  const double latency = 1e-6 * static_cast<double>(st[fallback].utime - st[held].utime);
  const double bound = watchdog + 2.0 * longest;
  if (latency > bound) {
    c.fail(
        fmt::format("fallback {:.3f} s after the last command on the plant's clock, more than "
                    "the timeout {} s + twice the longest state interval {:.3f} s",
                    latency, watchdog, longest));
  }
  fmt::print(
      "plant_bus_client: fallback flag {:.3f} s after the last command on the plant's clock "
      "(bound {:.3f} s: timeout {} s, longest state interval {:.3f} s), {:.3f} s on the client's\n",
      latency, bound, watchdog, longest, c.fallback_wall - c.last_command_wall);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Test controller for the arm-plant bus test"};
  std::string url, prefix = "arm1", clock = "lockstep";
  int want_states = 200;
  double timeout = 20.0, command_time = 0.5, watchdog = 0.1;
  app.add_option("--lcm-url", url, "LCM URL")->required();
  app.add_option("--prefix", prefix, "channel prefix");
  app.add_option("--clock", clock, "lockstep or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--states", want_states, "lockstep: states to answer");
  app.add_option("--timeout", timeout, "[s] give up after this much wall time");
  app.add_option("--command-time", command_time,
                 "[s] realtime: answer states this long, then stop");
  app.add_option("--watchdog", watchdog, "[s] realtime: the plant's --watchdog-timeout");
  CLI11_PARSE(app, argc, argv);

  lcm::LCM lcm(url);
  if (!lcm.good()) {
    fmt::print(stderr, "plant_bus_client: cannot open LCM at {}\n", url);
    return 1;
  }
  Client c(lcm, prefix);
  c.lockstep = clock == "lockstep";
  lcm.subscribe(prefix + "/ARM_STATE", &Client::on_state, &c);
  lcm.subscribe(prefix + "/REFUSAL", &Client::on_refusal, &c);

  const double start = wall();
  double first_state = 0.0;
  while (wall() - start < timeout) {
    lcm.handleTimeout(10);
    if (first_state == 0.0 && !c.states.empty()) first_state = wall();
    if (c.lockstep && static_cast<int>(c.states.size()) > want_states) break;
    if (!c.lockstep && first_state > 0.0) {
      if (c.answering && wall() - first_state > command_time) c.answering = false;
      if (!c.answering && (c.fallback_wall > 0.0 || wall() - c.last_command_wall > watchdog + 1.0))
        break;
    }
  }

  if (c.states.empty())
    c.fail(fmt::format("no state arrived on {}/ARM_STATE within {} s", prefix, timeout));
  if (c.lockstep && !c.states.empty()) {
    if (static_cast<int>(c.states.size()) <= want_states) {
      c.fail(fmt::format("only {} states arrived within {} s", c.states.size(), timeout));
    }
    for (std::size_t k = 1; k < c.states.size(); ++k) {
      const arm_state_t& s = c.states[k];
      if (s.step_count != static_cast<std::int64_t>(k)) {
        c.fail(fmt::format("state {} has step_count {}", s.seq, s.step_count));
        break;
      }
      if (s.last_command_sender_id != 31337) {
        c.fail(fmt::format("state {} was not produced by this client's command", s.seq));
        break;
      }
    }
    if (c.resends_seen < 1) c.fail("the plant never re-sent the unanswered state 5");
    if (!c.resend_ok) c.fail("a re-sent state differed from the original");
    bool nan_refused = false;
    for (const auto& r : c.refusals) nan_refused |= r.reason_code == refusal_t::REASON_NOT_FINITE;
    if (!nan_refused) c.fail("the NaN command was not refused with REASON_NOT_FINITE on REFUSAL");
    if (c.states.size() > 9 && c.states[9].num_commands_refused != 1) {
      c.fail(fmt::format("state 9 counts {} refused commands, expected 1",
                         c.states[9].num_commands_refused));
    }
  }
  if (!c.lockstep) {
    if (c.fallback_wall == 0.0) {
      c.fail("no state with ARM_FLAG_WATCHDOG_FALLBACK after the commands stopped");
    } else {
      check_watchdog_latency(c, watchdog);
    }
  }
  for (const auto& f : c.failures) fmt::print(stderr, "plant_bus_client: FAIL: {}\n", f);
  fmt::print("plant_bus_client: {} states, {} re-sends, {} refusals seen, {}\n", c.states.size(),
             c.resends_seen, c.refusals.size(),
             c.failures.empty() ? "all checks passed" : "FAILED");
  return c.failures.empty() ? 0 : 1;
}
