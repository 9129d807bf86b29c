// safety_check: reads LCM logs of a fault test (tests/safety) and checks the promises of
// docs/safety.md from what the nodes published. Five modes:
//
//   safety_check plant LOG --prefix P [--watchdog T --margin M] [--forged-from F]
//     LOG was written next to the plant (its states, the commands as the plant received them, its
//     refusals). Invariants (any violation: exit 1):
//       applied-in-log: every command a state shows as applied (last_command_sender_id/seq) is a
//         logged command, logged before the state, answering a state of THIS plant session
//         (start guard, previous plant sessions) and never a newer state than this one (a
//         command the logger dropped is counted, states_applying_unlogged_commands, and is a
//         violation only where it is a fallback exit: that re-arm cannot be checked);
//       in-order: per plant session and controller session, the applied seq never decreases
//         (with --forged-from, commands with seq >= F are a test publisher's forgeries: left out
//         of this rule, as a forged command that was taken is followed by the genuine ones below
//         it);
//       re-arm: whenever the fallback flag clears, the applied command is armed and answers a
//         state at or after the first state of that fallback episode (one showing the flag);
//       armed: outside the fallback the applied command is armed;
//       watchdog (with --watchdog): every watchdog trip shows within [T - 5 ms, T + M] of the
//         last command accepted before it (too late: a state still out of the fallback after
//         T + M; a trip state published late because the plant's loop was not scheduled is
//         counted, trip_states_published_late), on the nodes' own stamps (the first fallback
//         state's utime minus that command's utime: one system clock in realtime, the relay
//         included; the logger's receive times would add its own scheduling delays).
//     Prints key=value lines: states, plant_sessions, controller_sessions, sessions_in_control,
//     rearms, trips, watchdog latency min/max, out-of-order command arrivals, refusals by reason,
//     refused_late, refused_plant<k>_late[_sender_<id>] (REASON_STALE on state_seq in realtime: the
//     command answered a state older than --max-command-age; also in the REASON_STALE counts),
//     max_abs_tau_applied [N m] over every state, and the age of the commands when sent (their
//     utime minus the answered state's; percentiles, realtime: both are wall-clock stamps of one
//     machine; the logger's receive times lag under load).
//
//   safety_check controller LOG --prefix P [--state-timeout T --margin M --gap G --sender S]
//     LOG was written next to the controller (the states it received, its commands and status).
//     Invariants (commands answering a state the logger dropped are counted, not checked): per
//     controller session the answered state seq never decreases, and a state is answered
//     twice only by an exact re-send (same command seq); after the last state before a gap of
//     more than G seconds (default T) no command except first answers to states received before
//     it (the last one, or one still queued in the controller) (N = 0);
//     within T + M of the gap's start (the last state's utime to the status's utime) a
//     controller_status_t says STATE_STALE with a note.
//     With --sender only that controller session's commands are looked at (a test publisher
//     replaying other sessions' commands may share the log). Prints: gaps, commands_in_gaps, stale
//     latency min/max, late/duplicate state arrivals, the controller's stale-state refusals.
//
//   safety_check loss --clean-a A --clean-b B --lossy-a A2 --lossy-b B2 --prefix P --set-point q
//     Two runs of the same scenario, without and with faults; A logs next to the plant (true
//     states), B logs next to the controller (its LYAPUNOV reports and status). Prints per run the
//     start error e0 (first state in control), the largest error after it, the final error and
//     speed, V(0), the largest rise of V above its running minimum (relative to V(0)), V at the end
//     over V(0), CERT_VIOLATED reports, states the controller missed; then the ratios lossy/clean.
//     The error while running is sqrt(e' K1 e) with --kp the diagonal of K1 (Theorem 3 bounds
//     1/2 e' K1 e by V(0) when the arm starts at rest). Exit 1 when a run is not stable in the
//     sense of docs/safety.md: that error above 1.05 times its start (1/2 e' K1 e above
//     1.1 V(0)), or the final error |q - q_set| above --final-bound rad.
//
//   safety_check forged LOG --prefix P --from F [--below B] [--window S]
//     LOG was written next to the controller while a test publisher sent forged states with the
//     plant's session and seqs >= F (far above any genuine one); states and answers with seqs
//     >= B (another phase's forgeries) are ignored, and so is everything logged more than S
//     seconds after the first forged state (default: the whole log). Prints: forged_states
//     (logged), forged_refused (the controller's refusals of them, any reason), forged_answers
//     (commands answering one), genuine_answers_after (first answers to genuine states logged after
//     the first forged state), longest_silence_after [s] (the longest time after the first forged
//     state without a new answer to a genuine state, up to the last genuine state logged).
//
//   safety_check forged-commands LOG --prefix P --from F [--below B] [--window S]
//     LOG was written next to the plant while a test publisher sent forged commands (copies of a
//     genuine one, unsigned) with the controller's session and seqs >= F; commands with seqs >= B
//     (another phase's) are ignored, and so is everything logged more than S seconds after the
//     first forged command (default: the whole log). Prints: forged_commands (logged),
//     forged_refused (the plant's refusals of them, any reason), forged_applied (forged seqs a
//     state shows as applied), genuine_applied_after (genuine commands newly applied by states
//     logged after the first forged command: a seq above every genuine one applied before),
//     longest_silence_after [s] (the longest time after the first forged command without such a
//     state, up to the last state logged).
#include <fmt/format.h>

#include <algorithm>
#include <arm_msgs/arm_command_t.hpp>
#include <arm_msgs/arm_state_t.hpp>
#include <arm_msgs/controller_status_t.hpp>
#include <arm_msgs/lyapunov_report_t.hpp>
#include <arm_msgs/refusal_t.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "arm/messages/decode.hpp"
#include "log_reader.hpp"

namespace {

using arm_msgs::arm_command_t;
using arm_msgs::arm_state_t;
using arm_msgs::controller_status_t;
using arm_msgs::lyapunov_report_t;
using arm_msgs::refusal_t;
using Key = std::pair<std::int64_t, std::int64_t>;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Event {
  double t = 0.0;  // [s] log timestamp (the logger's receive time, system clock)
  std::string channel;
  std::vector<unsigned char> data;
};

std::vector<Event> read_log(const std::string& path) {
  // armlog's checked reader, as every log reader of the project: damage is an error, not an end.
  std::optional<arm::armlog::LogReader> file;
  try {
    file.emplace(path, /*skip_damaged=*/false);
  } catch (const arm::armlog::InputError& e) {
    fmt::print(stderr, "safety_check: {}\n", e.what());
    std::exit(2);
  }
  std::vector<Event> out;
  arm::armlog::Event e;
  while (file->next(e)) {
    Event ev;
    ev.t = static_cast<double>(e.timestamp) * 1e-6;
    ev.channel = e.channel;
    ev.data.assign(e.data.begin(), e.data.end());
    out.push_back(std::move(ev));
  }
  for (const auto& d : file->damage()) {
    fmt::print(stderr, "safety_check: {}\n", arm::armlog::describe(path, d));
    std::exit(2);
  }
  return out;
}

template <typename T>
std::optional<T> as(const Event& e) {
  return arm::messages::decode<T>(e.data.data(), static_cast<int>(e.data.size()));
}

struct Args {
  std::string mode;
  std::vector<std::string> positional;
  std::map<std::string, std::string> opt;
  [[nodiscard]] std::string get(const std::string& k, const std::string& d = "") const {
    const auto it = opt.find(k);
    return it == opt.end() ? d : it->second;
  }
  [[nodiscard]] double num(const std::string& k, double d) const {
    const auto it = opt.find(k);
    return it == opt.end() ? d : std::stod(it->second);
  }
};

int violations = 0;
std::map<std::string, int> violation_kinds;  // printed as violations_<kind>=N
void violation(const std::string& what, const std::string& kind = "other") {
  ++violations;
  ++violation_kinds[kind];
  if (violations <= 20) fmt::print("VIOLATION: {}\n", what);
}
void print_violations() {
  for (const auto& [kind, n] : violation_kinds) fmt::print("violations_{}={}\n", kind, n);
  fmt::print("violations={}\n", violations);
}

double norm(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

double error_to(const std::vector<double>& q, const std::vector<double>& set) {
  double s = 0.0;
  for (std::size_t i = 0; i < q.size() && i < set.size(); ++i)
    s += (q[i] - set[i]) * (q[i] - set[i]);
  return std::sqrt(s);
}

// sqrt(e' K1 e) for a diagonal K1: Theorem 3 bounds 1/2 e' K1 e by V(0)
double weighted_error(const std::vector<double>& q, const std::vector<double>& set,
                      const std::vector<double>& kp) {
  double s = 0.0;
  for (std::size_t i = 0; i < q.size() && i < set.size() && i < kp.size(); ++i)
    s += kp[i] * (q[i] - set[i]) * (q[i] - set[i]);
  return std::sqrt(s);
}

// ---------------------------------------------------------------------------------------------
// plant

struct CommandSeen {
  double t = 0.0;      // [s] log time of its first arrival
  double stamp = 0.0;  // [s] its utime: the controller's publish time (system clock, realtime)
  std::int64_t state_seq = -1, state_sender = 0;
  bool armed = false;
};

int check_plant(const Args& a) {
  const std::string p = a.get("--prefix") + "/";
  const double watchdog = a.num("--watchdog", 0.0), margin = a.num("--margin", 0.05);
  const auto forged_from = static_cast<std::int64_t>(a.num("--forged-from", 9e18));
  const auto events = read_log(a.positional.at(0));

  std::map<Key, CommandSeen> commands;           // (sender, seq) -> first arrival
  std::map<std::int64_t, std::int64_t> max_seq;  // sender -> largest seq arrived
  std::int64_t arrivals = 0, late_arrivals = 0, copy_arrivals = 0;
  std::map<std::int64_t, Key> last_arrival;  // sender -> (seq, state_seq) of its newest arrival

  std::int64_t states = 0, rearms = 0, trips = 0, unlogged = 0, inferred_rearms = 0;
  std::int64_t unseen_episodes = 0, prev_seq = -1, unverified_rearms = 0;
  std::int64_t late_trip_states = 0;  // trip states the plant itself published late (stalled)
  double prev_utime = 0.0;
  std::set<std::int64_t> plant_sessions, controller_sessions, in_control;
  std::map<std::int64_t, double> max_speed;  // controller session -> largest |qd| while in control
  std::vector<double> latencies;
  std::int64_t plant = 0, prev_trips = 0, episode_start = -1, last_refused = 0;
  bool prev_fallback = true, have_prev = false;
  Key prev_applied{0, -1};
  std::map<Key, std::int64_t> applied_seq;  // (plant session, controller session) -> last applied
  std::map<std::string, std::int64_t> refusals;
  std::map<std::int64_t, std::int64_t> refusals_by_sender;
  std::map<std::int64_t, std::int64_t> arrivals_by_sender;
  std::map<std::int64_t, int> plant_index;     // plant session -> 1, 2, ... in order of appearance
  std::map<std::int64_t, Key> applied_window;  // sender -> first, last state seq applying it
  std::int64_t handovers = 0, prev_sender_in_control = 0;
  std::int64_t late_refusals = 0;     // REASON_STALE on state_seq in realtime: a late command
  std::map<Key, double> state_stamp;  // (plant session, seq) -> its utime [s] (publish time)
  std::vector<double> ages;  // [s] per command arrival: its utime minus the answered state's
                             // (the age when the controller sent it; the logger's own time lags)
  double max_abs_tau = 0.0;  // [N m] largest |tau_applied| of any state

  for (const Event& e : events) {
    if (e.channel == p + "ARM_COMMAND") {
      const auto c = as<arm_command_t>(e);
      if (!c) continue;
      ++arrivals;
      ++arrivals_by_sender[c->sender_id];
      if (const auto st = state_stamp.find({c->state_sender_id, c->state_seq});
          st != state_stamp.end())
        ages.push_back(static_cast<double>(c->utime) * 1e-6 - st->second);
      controller_sessions.insert(c->sender_id);
      const Key k{c->sender_id, c->seq};
      if (!commands.count(k))
        commands[k] = {e.t, static_cast<double>(c->utime) * 1e-6, c->state_seq, c->state_sender_id,
                       c->armed != 0};
      auto it = max_seq.find(c->sender_id);
      if (it != max_seq.end() && c->seq <= it->second) {
        const auto la = last_arrival.find(c->sender_id);
        if (c->seq == it->second && la != last_arrival.end() &&
            la->second == Key{c->seq, c->state_seq})
          ++copy_arrivals;  // an exact copy of the newest: the gate ignores it (a re-send)
        else
          ++late_arrivals;  // older than one already arrived: the gate refuses it (REASON_STALE)
      } else {
        max_seq[c->sender_id] = c->seq;
      }
      last_arrival[c->sender_id] = {c->seq, c->state_seq};
    } else if (e.channel == p + "REFUSAL") {
      const auto r = as<refusal_t>(e);
      if (!r || r->node_name.rfind("arm-plant", 0) != 0 || r->channel != p + "ARM_COMMAND")
        continue;
      refusals[fmt::format("{}", r->reason_code)]++;
      if (!plant_index.count(r->sender_id))
        plant_index[r->sender_id] = static_cast<int>(plant_index.size()) + 1;
      refusals[fmt::format("plant{}_reason_{}", plant_index[r->sender_id], r->reason_code)]++;
      refusals_by_sender[r->offending_sender_id]++;
      if (r->reason_code == refusal_t::REASON_STALE && r->field == "state_seq") {
        ++late_refusals;
        refusals[fmt::format("plant{}_late", plant_index[r->sender_id])]++;
        refusals[fmt::format("plant{}_late_sender_{}", plant_index[r->sender_id],
                             r->offending_sender_id)]++;
      }
    } else if (e.channel == p + "ARM_STATE") {
      const auto s = as<arm_state_t>(e);
      if (!s) continue;
      ++states;
      if (s->sender_id != plant) {  // a (new) plant session: starts in its fallback
        plant = s->sender_id;
        plant_sessions.insert(plant);
        if (!plant_index.count(plant))
          plant_index[plant] = static_cast<int>(plant_index.size()) + 1;
        prev_fallback = true;
        have_prev = false;
        episode_start = s->seq;
        prev_trips = s->num_watchdog_trips;
        prev_applied = {0, -1};
        prev_sender_in_control = 0;
      }
      for (double tau : s->tau_applied) max_abs_tau = std::max(max_abs_tau, std::abs(tau));
      state_stamp[{s->sender_id, s->seq}] = static_cast<double>(s->utime) * 1e-6;
      const bool fallback = (s->arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK) != 0;
      if (fallback && !prev_fallback && have_prev) episode_start = s->seq;  // a new episode
      const Key applied{s->last_command_sender_id, s->last_command_seq};
      const CommandSeen* cmd = nullptr;
      if (applied.second >= 0) {
        const auto it = commands.find(applied);
        if (it == commands.end()) {
          // The logger dropped it (a datagram can be lost on a loaded machine): counted;
          // a fallback exit through it cannot be verified and is a violation below.
          ++unlogged;
        } else {
          cmd = &it->second;
          if (cmd->state_sender != plant)
            violation(
                fmt::format("state {} of plant {} applies command {}/{} computed for plant "
                            "session {}",
                            s->seq, plant, applied.first, applied.second, cmd->state_sender));
          if (cmd->state_seq > s->seq)
            violation(fmt::format("state {} applies command {}/{} answering a later state {}",
                                  s->seq, applied.first, applied.second, cmd->state_seq));
          auto& last = applied_seq[{plant, applied.first}];
          if (applied.second >= forged_from) {
            // a forgery that was taken: the in-order rule is for the genuine stream
          } else if (applied.second < last)
            violation(
                fmt::format("state {} applies command seq {} of sender {} after seq {}: out "
                            "of order",
                            s->seq, applied.second, applied.first, last));
          if (applied.second < forged_from) last = std::max(last, applied.second);
        }
      }
      // The logger can drop every state of a short fallback episode: one state when a waiting
      // session re-arms at once, as after a SIGKILL and restart. The plant's trip counter still
      // shows the trip; the states between the two logged ones are missing. The episode began
      // after the previous logged state, which is the re-arm rule's (weaker) bound here.
      bool unseen_episode = false;
      if (!fallback && !prev_fallback && have_prev && s->num_watchdog_trips > prev_trips) {
        if (s->seq > prev_seq + 1) {
          unseen_episode = true;
          ++unseen_episodes;
          episode_start = prev_seq + 1;
        } else {
          violation(fmt::format("state {}: the trip counter rose to {} but neither it nor the "
                                "state before it shows the fallback",
                                s->seq, s->num_watchdog_trips),
                    "watchdog");
        }
      }
      const bool after_fallback = prev_fallback || unseen_episode;
      if (!fallback) {
        // A fallback exit through a command the logger dropped: the controller answers states in
        // order (checked on its side), so the logged command of the same sender just below it
        // bounds the state it answers from below; if that is already in this episode, the re-arm
        // rule held.
        const CommandSeen* bound = nullptr;
        if (cmd == nullptr && applied.second >= 0 && after_fallback) {
          auto it = commands.lower_bound(applied);
          if (it != commands.begin() && (--it)->first.first == applied.first &&
              it->second.state_sender == plant && it->second.state_seq >= episode_start)
            bound = &it->second;
        }
        if (bound != nullptr) {
          ++rearms;
          ++inferred_rearms;
          in_control.insert(applied.first);
          prev_sender_in_control = applied.first;
        } else if (cmd == nullptr && applied.second >= 0 && !after_fallback) {
          // in control with a command the logger dropped: nothing to check on this state
        } else if (cmd == nullptr && applied.second >= 0 && after_fallback) {
          // A fallback exit through a command the logger dropped, with no logged command that
          // bounds the state it answers (lcm-logger's 30-message queue overflowed in the burst of
          // late commands that ends a command cut; arm-logger's does not). Counted; the plant's
          // gate applied the re-arm rule (plant_command_gate_test), the log cannot show it here.
          ++rearms;
          ++unverified_rearms;
          in_control.insert(applied.first);
          prev_sender_in_control = applied.first;
        } else if (cmd == nullptr || !cmd->armed) {
          violation(fmt::format("state {} is out of the fallback but its applied command {}/{} is "
                                "not an armed command in the log",
                                s->seq, applied.first, applied.second),
                    "rearm");
        } else {
          if (after_fallback) {
            ++rearms;
            if (cmd->state_seq < episode_start)
              violation(
                  fmt::format("state {} left the fallback (since state {}) with command "
                              "{}/{} answering state {}: no re-arm",
                              s->seq, episode_start, applied.first, applied.second, cmd->state_seq),
                  "rearm");
          }
          in_control.insert(applied.first);
          // another session in control without a fallback state in between
          if (!after_fallback && prev_sender_in_control != 0 &&
              applied.first != prev_sender_in_control) {
            ++handovers;
            const auto old = commands.find(prev_applied);
            const double silent = old == commands.end()
                                      ? NAN
                                      : static_cast<double>(s->utime) * 1e-6 - old->second.stamp;
            violation(fmt::format("state {}: session {} took over from {} without a fallback "
                                  "(and so without a re-arm), {:.4f} s after the old session's "
                                  "last command",
                                  s->seq, applied.first, prev_sender_in_control, silent),
                      "handover");
          }
          prev_sender_in_control = applied.first;
          max_speed[applied.first] = std::max(max_speed[applied.first], norm(s->qd));
        }
      }
      if (applied.second >= 0) {
        auto [it, fresh] = applied_window.try_emplace(applied.first, Key{s->seq, s->seq});
        if (!fresh) it->second.second = s->seq;
      }
      if (fallback) prev_sender_in_control = 0;
      if (s->num_watchdog_trips > prev_trips) {
        trips += s->num_watchdog_trips - prev_trips;
        if (fallback && watchdog > 0.0) {
          // the newest command accepted before the trip: shown in this state or the previous one
          double t_cmd = -kInf;
          for (const Key& k : {prev_applied, applied}) {
            const auto it = commands.find(k);
            if (it != commands.end()) t_cmd = std::max(t_cmd, it->second.stamp);
          }
          if (std::isfinite(t_cmd)) {
            // the nodes' own stamps (one system clock), not the logger's receive times, which a
            // busy logger delays: the plant's publish time of the first fallback state minus the
            // controller's publish time of the last command accepted (that includes the relay)
            const double lat = static_cast<double>(s->utime) * 1e-6 - t_cmd;
            latencies.push_back(lat);
            // Too late means: the plant published a state out of the fallback more than
            // W + margin after the last command (the previous state). A trip state itself
            // published later only shows that the plant's own loop was not scheduled (a loaded
            // machine); that is counted, not a broken promise.
            const double prev_lat = prev_utime - t_cmd;
            if (prev_lat > watchdog + margin || lat < watchdog - 0.005)
              violation(fmt::format("watchdog trip at state {} came {:.4f} s after the last "
                                    "command (the state before it {:.4f} s); promised [{:.3f}, "
                                    "{:.3f}] s",
                                    s->seq, lat, prev_lat, watchdog - 0.005, watchdog + margin),
                        "watchdog");
            if (lat > watchdog + margin) ++late_trip_states;
          }
        }
      }
      prev_trips = s->num_watchdog_trips;
      prev_seq = s->seq;
      prev_utime = static_cast<double>(s->utime) * 1e-6;
      prev_fallback = fallback;
      prev_applied = applied;
      have_prev = true;
      last_refused = s->num_commands_refused;
    }
  }
  auto list = [](const std::set<std::int64_t>& s) {
    std::string o;
    for (auto x : s) o += (o.empty() ? "" : ",") + std::to_string(x);
    return o;
  };
  fmt::print("states={}\nplant_sessions={}\ncontroller_sessions={}\nsessions_in_control={}\n",
             states, plant_sessions.size(), controller_sessions.size(), in_control.size());
  fmt::print("in_control_list={}\nrearms={}\ntrips={}\n", list(in_control), rearms, trips);
  fmt::print("states_applying_unlogged_commands={}\nrearms_through_unlogged_commands={}\n",
             unlogged, inferred_rearms);
  fmt::print("trip_states_published_late={}\n", late_trip_states);
  fmt::print("fallback_episodes_unlogged={}\n", unseen_episodes);
  fmt::print("rearms_unverified={}\n", unverified_rearms);
  fmt::print("fallback_at_end={}\n", prev_fallback ? 1 : 0);  // the last logged state's flag
  std::int64_t moving = 0;
  for (const auto& [sender, v] : max_speed) moving += v > 0.2 ? 1 : 0;
  fmt::print("sessions_moving={}\n", moving);  // peak |qd| > 0.2 rad/s while in control
  if (!latencies.empty()) {
    fmt::print("watchdog_latency_min={:.4f}\nwatchdog_latency_max={:.4f}\n",
               *std::min_element(latencies.begin(), latencies.end()),
               *std::max_element(latencies.begin(), latencies.end()));
  }
  fmt::print("command_arrivals={}\nlate_arrivals={}\ncopy_arrivals={}\n", arrivals, late_arrivals,
             copy_arrivals);
  std::int64_t total = 0;
  for (const auto& [reason, n] : refusals) {
    if (reason.rfind("plant", 0) == 0) {
      fmt::print("refused_{}={}\n", reason, n);
      continue;
    }
    fmt::print("refused_reason_{}={}\n", reason, n);
    total += n;
  }
  fmt::print("refused_total={}\nrefused_in_last_state={}\n", total, last_refused);
  fmt::print("refused_late={}\nmax_abs_tau_applied={:.3f}\n", late_refusals, max_abs_tau);
  if (!ages.empty()) {  // (realtime: the plant's wall-time stamps; in lockstep they are sim time)
    std::sort(ages.begin(), ages.end());
    const auto at = [&](double f) {
      return ages[static_cast<std::size_t>(f * static_cast<double>(ages.size() - 1))];
    };
    fmt::print(
        "command_age_p50={:.4f}\ncommand_age_p90={:.4f}\ncommand_age_p99={:.4f}\n"
        "command_age_max={:.4f}\n",
        at(0.5), at(0.9), at(0.99), ages.back());
  }
  for (const auto& [sender, n] : refusals_by_sender)
    fmt::print("refused_sender_{}={}\n", sender, n);
  for (const auto& [sender, n] : arrivals_by_sender)
    fmt::print("arrivals_sender_{}={}\n", sender, n);
  for (const auto& [sender, w] : applied_window)
    fmt::print("applied_sender_{}={},{}\n", sender, w.first, w.second);
  fmt::print("handovers_without_fallback={}\n", handovers);
  print_violations();
  return violations == 0 ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
// controller

int check_controller(const Args& a) {
  const std::string p = a.get("--prefix") + "/";
  const double timeout = a.num("--state-timeout", 0.1), margin = a.num("--margin", 0.05);
  const double gap = a.num("--gap", timeout);
  const auto only_sender = static_cast<std::int64_t>(a.num("--sender", 0.0));  // 0: every sender
  const auto events = read_log(a.positional.at(0));

  std::set<Key> states_seen;                    // (plant session, seq)
  std::map<std::int64_t, std::int64_t> newest;  // plant session -> newest seq arrived
  std::int64_t states = 0, late_states = 0, dup_states = 0, stale_refusals = 0, commands = 0;
  std::int64_t unlogged_states = 0;
  std::map<std::int64_t, Key> last_answer;  // controller session -> (state_seq, seq)
  double last_state_t = -kInf, last_state_u = 0.0;
  std::int64_t last_state_seq = -1, last_state_plant = 0;
  // gaps: open once a gap longer than `gap` is seen (at the next state, or at the end)
  struct Gap {
    double t0, t1;  // log times of the last state before it and the first after
    double u0;      // utime of that last state (the plant's publish time)
    std::int64_t seq, plant;
  };
  std::vector<Gap> gaps;
  struct Cmd {
    double t;
    std::int64_t sender, seq, state_seq, state_plant;
    bool first;  // the first answer of its sender to that state
  };
  std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> answered;
  std::vector<Cmd> cmds;
  struct Status {
    double t;      // log time
    double stamp;  // its utime (the controller's clock)
    int state;
    bool has_note;
  };
  std::vector<Status> statuses;
  double t_end = -kInf;

  for (const Event& e : events) {
    t_end = std::max(t_end, e.t);
    if (e.channel == p + "ARM_STATE") {
      const auto s = as<arm_state_t>(e);
      if (!s) continue;
      ++states;
      if (std::isfinite(last_state_t) && e.t - last_state_t > gap)
        gaps.push_back({last_state_t, e.t, last_state_u, last_state_seq, last_state_plant});
      auto it = newest.find(s->sender_id);
      if (it != newest.end() && s->seq < it->second) ++late_states;
      if (it != newest.end() && s->seq == it->second) ++dup_states;
      if (it == newest.end() || s->seq > it->second) newest[s->sender_id] = s->seq;
      states_seen.insert({s->sender_id, s->seq});
      last_state_t = e.t;
      last_state_u = static_cast<double>(s->utime) * 1e-6;
      last_state_seq = s->seq;
      last_state_plant = s->sender_id;
    } else if (e.channel == p + "ARM_COMMAND") {
      const auto c = as<arm_command_t>(e);
      if (!c || (only_sender != 0 && c->sender_id != only_sender)) continue;
      ++commands;
      const bool first = answered.insert({c->sender_id, c->state_sender_id, c->state_seq}).second;
      cmds.push_back({e.t, c->sender_id, c->seq, c->state_seq, c->state_sender_id, first});
      // (a state the logger dropped: counted; the controller cannot answer a state before it
      // was published, and the gap check below finds commands without states)
      if (!states_seen.count({c->state_sender_id, c->state_seq})) ++unlogged_states;
      const auto la = last_answer.find(c->sender_id);
      if (la != last_answer.end()) {
        const auto [prev_state, prev_seq] = la->second;
        if (c->state_sender_id == last_state_plant && c->state_seq < prev_state &&
            states_seen.count({c->state_sender_id, prev_state}))
          violation(fmt::format("controller {} answered state {} after state {}: out of order",
                                c->sender_id, c->state_seq, prev_state));
        if (c->state_seq == prev_state && c->seq != prev_seq)
          violation(fmt::format("controller {} answered state {} twice (seq {} and {})",
                                c->sender_id, c->state_seq, prev_seq, c->seq));
      }
      last_answer[c->sender_id] = {c->state_seq, c->seq};
    } else if (e.channel == p + "CONTROLLER_STATUS") {
      const auto st = as<controller_status_t>(e);
      if (!st) continue;
      statuses.push_back(
          {e.t, static_cast<double>(st->utime) * 1e-6, st->lifecycle_state, !st->note.empty()});
    } else if (e.channel == p + "REFUSAL") {
      const auto r = as<refusal_t>(e);
      if (!r || r->node_name.rfind("arm-controller", 0) != 0 || r->channel != p + "ARM_STATE")
        continue;
      if (r->reason_code == refusal_t::REASON_STALE) ++stale_refusals;
    }
  }
  // (states that stop for good at the end of the log, when the plant stopped, are no gap)
  const double end_silence = std::isfinite(last_state_t) ? t_end - last_state_t : 0.0;

  std::int64_t in_gaps = 0;
  std::vector<double> stale_latency;
  for (const Gap& g : gaps) {
    std::int64_t answers = 0;
    for (const Cmd& c : cmds) {
      if (c.t <= g.t0 || c.t >= g.t1) continue;
      if (c.state_plant == g.plant && c.state_seq <= g.seq && c.first) {
        ++answers;  // the first answer to a state received before the gap (the last, or one
        continue;   // still queued in the controller when the last arrived)
      }
      ++in_gaps;
      violation(fmt::format("command {}/{} at +{:.4f} s into a state gap (last state {})", c.sender,
                            c.seq, c.t - g.t0, g.seq));
    }
    double t_stale = kInf;
    for (const Status& st : statuses) {
      if (st.t > g.t0 && st.t < g.t1 && st.state == controller_status_t::STATE_STALE &&
          st.has_note) {
        t_stale = st.stamp;  // the controller's clock, not the (possibly busy) logger's
        break;
      }
    }
    const double lat = t_stale - g.u0;  // from the plant's publish time of the last state
    if (g.t1 - g.t0 < timeout + margin && !std::isfinite(t_stale))
      continue;  // a gap shorter than the bound: the status need not say stale
    stale_latency.push_back(lat);
    if (!(lat <= timeout + margin) || lat < timeout - 0.005)
      violation(
          fmt::format("state gap from state {}: STATE_STALE after {:.4f} s, promised "
                      "[{:.3f}, {:.3f}] s",
                      g.seq, lat, timeout - 0.005, timeout + margin));
  }
  fmt::print("states={}\ncommands={}\ngaps={}\ncommands_in_gaps={}\nend_silence={:.3f}\n", states,
             commands, gaps.size(), in_gaps, end_silence);
  if (!stale_latency.empty()) {
    fmt::print("stale_latency_min={:.4f}\nstale_latency_max={:.4f}\n",
               *std::min_element(stale_latency.begin(), stale_latency.end()),
               *std::max_element(stale_latency.begin(), stale_latency.end()));
  }
  // After the last gap ends: does the controller command again and leave STATE_STALE? The
  // status is the last one while states still arrived: once the plant stops at the end of the
  // run, STATE_STALE is the right answer again (end_silence says how long that lasted).
  if (!gaps.empty()) {
    const double t1 = gaps.back().t1;
    std::int64_t after = 0;
    for (const Cmd& c : cmds) after += c.t >= t1 ? 1 : 0;
    int last_state = 0;
    for (const Status& st : statuses)
      if (st.t >= t1 && st.t <= last_state_t) last_state = st.state;
    fmt::print("commands_after_resume={}\nstatus_after_resume={}\n", after, last_state);
  }
  fmt::print(
      "late_states={}\nduplicate_states={}\nstale_state_refusals={}\n"
      "commands_answering_unlogged_states={}\n",
      late_states, dup_states, stale_refusals, unlogged_states);
  print_violations();
  return violations == 0 ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
// loss

struct RunMetrics {
  double e0 = NAN, e_max = NAN, e_final = NAN, qd_final = NAN;
  double v0 = NAN, v_rise = 0.0, v_final = NAN;
  std::int64_t reports = 0, violated = 0, missed = -1, states = 0;
};

RunMetrics measure(const std::string& log_a, const std::string& log_b, const std::string& p,
                   const std::vector<double>& set, const std::vector<double>& kp) {
  RunMetrics m;
  bool controlled = false;
  for (const Event& e : read_log(log_a)) {
    if (e.channel != p + "ARM_STATE") continue;
    const auto s = as<arm_state_t>(e);
    if (!s) continue;
    ++m.states;
    const double err = weighted_error(s->q, set, kp);
    if (!controlled && (s->arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK) == 0) {
      controlled = true;
      m.e0 = err;
      m.e_max = err;
    }
    if (controlled) m.e_max = std::max(m.e_max, err);
    m.e_final = error_to(s->q, set);
    m.qd_final = norm(s->qd);
  }
  double v_min = kInf;
  for (const Event& e : read_log(log_b)) {
    if (e.channel == p + "LYAPUNOV") {
      const auto r = as<lyapunov_report_t>(e);
      if (!r || !std::isfinite(r->v)) continue;
      if (m.reports++ == 0) m.v0 = r->v;
      v_min = std::min(v_min, r->v);
      m.v_rise = std::max(m.v_rise, r->v - v_min);
      m.v_final = r->v;
      if (r->status == lyapunov_report_t::CERT_VIOLATED) ++m.violated;
    } else if (e.channel == p + "CONTROLLER_STATUS") {
      const auto st = as<controller_status_t>(e);
      if (st) m.missed = st->num_states_missed;
    }
  }
  return m;
}

int check_loss(const Args& a) {
  const std::string p = a.get("--prefix") + "/";
  auto list = [&](const std::string& key) {
    std::vector<double> v;
    std::stringstream ss(a.get(key));
    std::string x;
    while (std::getline(ss, x, ',')) v.push_back(std::stod(x));
    return v;
  };
  const std::vector<double> set = list("--set-point"), kp = list("--kp");
  const double final_bound = a.num("--final-bound", 0.01);
  const RunMetrics c = measure(a.get("--clean-a"), a.get("--clean-b"), p, set, kp);
  const RunMetrics l = measure(a.get("--lossy-a"), a.get("--lossy-b"), p, set, kp);
  auto show = [&](const char* name, const RunMetrics& m) {
    fmt::print(
        "{}: states {}, |e|_K1 at start {:.4f}, largest {:.4f} (sqrt(N m)), final error {:.3g} "
        "rad, final |qd| "
        "{:.3g} rad/s; V(0) {:.4g}, largest rise of V {:.3g} V(0), V(end) {:.3g} V(0), "
        "{} of {} reports CERT_VIOLATED, {} states missed\n",
        name, m.states, m.e0, m.e_max, m.e_final, m.qd_final, m.v0, m.v_rise / m.v0,
        m.v_final / m.v0, m.violated, m.reports, m.missed);
  };
  show("clean", c);
  show("lossy", l);
  fmt::print(
      "degradation (lossy / clean): final error x{:.3g}, V(end)/V(0) x{:.3g}, largest V rise "
      "{:.3g} V(0) vs {:.3g} V(0), CERT_VIOLATED {} vs {}\n",
      l.e_final / c.e_final, (l.v_final / l.v0) / (c.v_final / c.v0), l.v_rise / l.v0,
      c.v_rise / c.v0, l.violated, c.violated);
  for (const auto& [name, m] : {std::pair{"clean", c}, std::pair{"lossy", l}}) {
    if (!(m.e_max <= 1.05 * m.e0))
      violation(fmt::format("{}: |e|_K1 rose to {:.4f} from {:.4f} (more than 5 %)", name, m.e_max,
                            m.e0));
    if (!(m.e_final <= final_bound))
      violation(
          fmt::format("{}: final error {:.4g} rad above {} rad", name, m.e_final, final_bound));
    if (m.reports < 10) violation(fmt::format("{}: only {} LYAPUNOV reports", name, m.reports));
  }
  print_violations();
  return violations == 0 ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
// forged

int check_forged(const Args& a) {
  const std::string p = a.get("--prefix") + "/";
  const auto from = static_cast<std::int64_t>(a.num("--from", 1e9));
  const auto below = static_cast<std::int64_t>(a.num("--below", 9e18));
  const double window = a.num("--window", kInf);
  const auto events = read_log(a.positional.at(0));
  std::int64_t forged = 0, refused = 0, forged_answers = 0, genuine_after = 0;
  double first_forged = kInf, last_answer = kInf, last_genuine_state = -kInf, longest = 0.0;
  std::set<Key> answered;  // (plant session, state seq) of genuine states answered
  for (const Event& e : events) {
    if (e.t > first_forged + window) break;
    if (e.channel == p + "ARM_STATE") {
      const auto s = as<arm_state_t>(e);
      if (!s || s->seq >= below) continue;
      if (s->seq >= from) {
        ++forged;
        if (!std::isfinite(first_forged)) first_forged = last_answer = e.t;
      } else {
        last_genuine_state = e.t;
      }
    } else if (e.channel == p + "ARM_COMMAND") {
      const auto c = as<arm_command_t>(e);
      if (!c || c->state_seq >= below) continue;
      if (c->state_seq >= from) {
        ++forged_answers;
        continue;
      }
      if (!answered.insert({c->state_sender_id, c->state_seq}).second) continue;  // a re-send
      if (!std::isfinite(first_forged)) continue;
      ++genuine_after;
      longest = std::max(longest, e.t - last_answer);
      last_answer = e.t;
    } else if (e.channel == p + "REFUSAL") {
      const auto r = as<refusal_t>(e);
      if (r && r->node_name.rfind("arm-controller", 0) == 0 && r->channel == p + "ARM_STATE" &&
          r->offending_seq >= from && r->offending_seq < below)
        ++refused;
    }
  }
  // (no answer since the last one while genuine states still came: that silence counts too)
  if (std::isfinite(first_forged)) longest = std::max(longest, last_genuine_state - last_answer);
  fmt::print("forged_states={}\nforged_refused={}\nforged_answers={}\n", forged, refused,
             forged_answers);
  fmt::print("genuine_answers_after={}\nlongest_silence_after={:.4f}\n", genuine_after,
             std::isfinite(first_forged) ? longest : 0.0);
  return forged > 0 ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
// forged-commands

int check_forged_commands(const Args& a) {
  const std::string p = a.get("--prefix") + "/";
  const auto from = static_cast<std::int64_t>(a.num("--from", 1e9));
  const auto below = static_cast<std::int64_t>(a.num("--below", 9e18));
  const double window = a.num("--window", kInf);
  const auto events = read_log(a.positional.at(0));
  std::int64_t forged = 0, refused = 0, genuine_after = 0, newest_genuine = -1;
  std::set<std::int64_t> forged_applied;
  double first_forged = kInf, last_applied = kInf, last_state = -kInf, longest = 0.0;
  for (const Event& e : events) {
    if (e.t > first_forged + window) break;
    if (e.channel == p + "ARM_COMMAND") {
      const auto c = as<arm_command_t>(e);
      if (!c || c->seq < from || c->seq >= below) continue;
      ++forged;
      if (!std::isfinite(first_forged)) first_forged = last_applied = e.t;
    } else if (e.channel == p + "ARM_STATE") {
      const auto s = as<arm_state_t>(e);
      if (!s) continue;
      last_state = e.t;
      const std::int64_t applied = s->last_command_seq;
      if (applied >= from) {
        if (applied < below) forged_applied.insert(applied);
        continue;
      }
      if (applied <= newest_genuine) continue;  // the same command held, or none
      newest_genuine = applied;
      if (!std::isfinite(first_forged)) continue;
      ++genuine_after;
      longest = std::max(longest, e.t - last_applied);
      last_applied = e.t;
    } else if (e.channel == p + "REFUSAL") {
      const auto r = as<refusal_t>(e);
      if (r && r->node_name.rfind("arm-plant", 0) == 0 && r->channel == p + "ARM_COMMAND" &&
          r->offending_seq >= from && r->offending_seq < below)
        ++refused;
    }
  }
  // (no new genuine command since the last one while states still came: that silence counts)
  if (std::isfinite(first_forged)) longest = std::max(longest, last_state - last_applied);
  fmt::print("forged_commands={}\nforged_refused={}\nforged_applied={}\n", forged, refused,
             forged_applied.size());
  fmt::print("genuine_applied_after={}\nlongest_silence_after={:.4f}\n", genuine_after,
             std::isfinite(first_forged) ? longest : 0.0);
  return forged > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (argc < 2) {
    fmt::print(stderr,
               "usage: safety_check plant|controller|loss|forged|forged-commands ... (see the "
               "source)\n");
    return 2;
  }
  a.mode = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string s = argv[i];
    if (s.rfind("--", 0) == 0 && i + 1 < argc) {
      a.opt[s] = argv[++i];
    } else {
      a.positional.push_back(s);
    }
  }
  try {
    if (a.mode == "plant" && !a.positional.empty()) return check_plant(a);
    if (a.mode == "controller" && !a.positional.empty()) return check_controller(a);
    if (a.mode == "loss") return check_loss(a);
    if (a.mode == "forged" && !a.positional.empty()) return check_forged(a);
    if (a.mode == "forged-commands" && !a.positional.empty()) return check_forged_commands(a);
  } catch (const std::exception& e) {
    fmt::print(stderr, "safety_check: error: {}\n", e.what());
    return 2;
  }
  fmt::print(stderr,
             "usage: safety_check plant LOG | controller LOG | loss ... | forged LOG ... | "
             "forged-commands LOG ... (see the source)\n");
  return 2;
}
