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
      const double latency = c.fallback_wall - c.last_command_wall;
      // The watchdog checks once per step; beyond the timeout allow 0.1 s for the two processes'
      // scheduling on a loaded machine.
      if (latency > watchdog + 0.1)
        c.fail(fmt::format("fallback after {:.3f} s, timeout {} s", latency, watchdog));
      fmt::print("plant_bus_client: fallback flag {:.3f} s after the last command (timeout {} s)\n",
                 latency, watchdog);
    }
  }
  for (const auto& f : c.failures) fmt::print(stderr, "plant_bus_client: FAIL: {}\n", f);
  fmt::print("plant_bus_client: {} states, {} re-sends, {} refusals seen, {}\n", c.states.size(),
             c.resends_seen, c.refusals.size(),
             c.failures.empty() ? "all checks passed" : "FAILED");
  return c.failures.empty() ? 0 : 1;
}
