// A run read back from its log (read_run, certificate_summary) and the texts of a report
// (format_provenance, format_summary). The expect: checks are in run_report_checks.cpp.
#include "run_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>

#include "arm/messages/decode.hpp"
#include "arm/messages/wire_reader.hpp"
#include "arm/task/objective.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/parameter_estimate_t.hpp"
#include "arm_msgs/provenance_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "arm_msgs/supervisor_event_t.hpp"
#include "log_reader.hpp"
#include "provenance.hpp"
#include "run_report_vectors.hpp"

namespace arm::launch {

namespace {

// The header fields every message starts with, after the 8-byte fingerprint (big-endian).
bool header(const armlog::Event& ev, std::int64_t& sender, std::int64_t& seq) {
  if (ev.data.size() < 32) return false;
  const std::uint8_t* b = ev.data.data();
  auto be64 = [&](int off) {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v = (v << 8U) | b[off + i];
    return static_cast<std::int64_t>(v);
  };
  sender = be64(16);
  seq = be64(24);
  return true;
}

template <typename T>
std::optional<T> decode(const armlog::Event& ev) {
  return messages::decode<T>(ev.data.data(), static_cast<int>(ev.data.size()));
}

std::string vec(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += fmt::format("{}{:.4g}", i ? ", " : "", v[i]);
  return out + "]";
}

}  // namespace

std::string supervisor_event_name(int code) {
  using arm_msgs::supervisor_event_t;
  switch (code) {
    case supervisor_event_t::EVENT_TASK:
      return "task";
    case supervisor_event_t::EVENT_STALL_PLANNED:
      return "stall_planned";
    case supervisor_event_t::EVENT_PLAN_FAILED:
      return "plan_failed";
    case supervisor_event_t::EVENT_NEAR_GOAL:
      return "near_goal";
    case supervisor_event_t::EVENT_STALL_IGNORED:
      return "stall_ignored";
    default:
      return "unknown";
  }
}

std::string stall_reason_name(int code) {
  switch (code) {
    case arm_msgs::stall_event_t::STALL_LOCAL_MINIMUM:
      return "local_minimum";
    case arm_msgs::stall_event_t::STALL_SINGULARITY:
      return "singularity";
    case arm_msgs::stall_event_t::STALL_NO_PROGRESS:
      return "no_progress";
    default:
      return "other";
  }
}

RunReport read_run(const Scenario& s, const std::string& log) {
  RunReport r;
  r.log = log;
  r.dt = s.plant.dt;
  // armlog's checked reader: it stops at the first event it cannot trust (a cut log, a corrupted
  // length) and says where; what came before is reported.
  std::optional<armlog::LogReader> file;
  try {
    file.emplace(log, /*skip_damaged=*/false);
  } catch (const armlog::InputError& e) {
    throw ScenarioError(e.what());
  }
  const std::string p = s.channel_prefix() + "/";
  const std::string ch_state = p + "ARM_STATE", ch_command = p + "ARM_COMMAND",
                    ch_status = p + "CONTROLLER_STATUS", ch_lyapunov = p + "LYAPUNOV",
                    ch_refusal = p + "REFUSAL", ch_stall = p + "ARM_STALL",
                    ch_supervisor = p + "SUPERVISOR", ch_estimate = p + "PARAMETER_ESTIMATE";
  std::map<std::string, std::map<std::int64_t, std::set<std::int64_t>>> seen;
  // sim time of each state, by (plant session, seq), to place commands and reports in sim time
  std::map<std::pair<std::int64_t, std::int64_t>, double> state_time;
  std::int64_t plant_session = 0;
  std::string law;  // law of the newest armed command
  std::set<std::pair<std::int64_t, std::int64_t>> refusals_seen;
  // (plant session, seq) of the logged states in the plant's fallback (a trip's, or the start-up
  // one before the first command, which a busy machine can make last a few steps)
  std::set<std::pair<std::int64_t, std::int64_t>> trip_fallback;
  // The last plant session's logged states (sim time, held command seq, trips), to find the
  // stall before each trip: the plant held one command from its arrival until the fallback.
  struct Held {
    double t;
    std::int64_t command_seq, trips;
  };
  std::vector<Held> held;
  std::int64_t status_seq = -1;
  // The sim time of state `seq`: exact if the log holds it, else (a state the logger missed)
  // from the newest logged state, at one step per seq (lockstep; realtime states may skip steps,
  // which makes this an estimate that is never late).
  std::int64_t known_seq = -1;
  double known_t = 0.0;
  auto time_of = [&](std::int64_t sender, std::int64_t seq) {
    const auto it = state_time.find({sender, seq});
    if (it != state_time.end()) return it->second;
    if (known_seq < 0) return 0.0;
    return known_t + static_cast<double>(seq - known_seq) * r.dt;
  };
  // Evidence of each swap comes from two channels (commands and Lyapunov reports, both placed
  // at the sim time of the state they answer), so one datagram the logger dropped does not hide
  // it. After the log is read they are put in time order and split into runs of one law.
  std::vector<std::pair<double, std::string>> law_seen;  // (sim time, law)
  auto saw_law = [&](const std::string& name, double t) {
    if (!name.empty()) law_seen.emplace_back(t, name);
  };
  armlog::Event event;
  const armlog::Event* ev = &event;
  while (file->next(event)) {
    ++r.events;
    std::int64_t sender = 0, seq = 0;
    if (ev->channel.ends_with("/PROVENANCE")) {
      if (const auto m = decode<arm_msgs::provenance_t>(*ev)) {
        if (!r.provenance) {
          r.provenance = ProvenanceSeen{m->writer,          m->run_mode,
                                        m->project_version, m->source_revision,
                                        m->build_type,      m->scenario_path,
                                        m->scenario_sha256, m->robot_path,
                                        m->robot_sha256,    m->actuators_assumed != 0};
        }
      } else {
        ++r.provenance_malformed;
      }
    }
    if (!header(*ev, sender, seq)) continue;
    if (ev->channel.rfind(p, 0) != 0) continue;  // another arm's channel
    auto& stats = r.channels[ev->channel][sender];
    ++stats.events;
    if (seen[ev->channel][sender].insert(seq).second) {
      ++stats.unique;
      stats.first_seq = stats.first_seq < 0 ? seq : std::min(stats.first_seq, seq);
      stats.last_seq = std::max(stats.last_seq, seq);
    } else if (ev->channel == ch_state || ev->channel == ch_command || ev->channel == ch_stall ||
               ev->channel == ch_supervisor || ev->channel == ch_lyapunov) {
      // a re-send (lockstep states and commands, stall events, decisions) or a duplicated
      // datagram: same content, counted once
      continue;
    }
    if (ev->channel == ch_state) {
      const auto m = decode<arm_msgs::arm_state_t>(*ev);
      if (!m) {
        ++r.undecodable;
        continue;
      }
      const double t = static_cast<double>(m->sim_utime) * 1e-6;
      state_time[{m->sender_id, m->seq}] = t;
      const bool fallback = (m->arm_flags & arm_msgs::arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK) != 0;
      if (fallback) trip_fallback.insert({m->sender_id, m->seq});
      known_seq = m->seq;
      known_t = t;
      if (m->sender_id != plant_session) {  // a new plant session: count from here
        plant_session = m->sender_id;
        r.states = 0;
        r.first_t = t;
        r.watchdog_trips = 0;
        held.clear();
        r.clock_offsets.clear();
      }
      r.clock_offsets.emplace_back(t, static_cast<double>(m->utime) * 1e-6 - t);
      held.push_back({t, m->last_command_seq, m->num_watchdog_trips});
      r.watchdog_trips = std::max(r.watchdog_trips, m->num_watchdog_trips);
      ++r.states;
      r.last_t = std::max(r.last_t, t);
      if (t >= r.final_state_t) {
        r.final_state_t = t;
        r.final_q = m->q;
        r.final_qd = m->qd;
        r.final_in_fallback = fallback;
      }
      for (std::size_t j = 0; j < m->tau_applied.size(); ++j) {
        const double a = std::abs(m->tau_applied[j]);
        if (std::isfinite(a) && a > r.peak_torque) {
          r.peak_torque = a;
          r.peak_joint = static_cast<int>(j);
          r.peak_t = t;
        }
      }
    } else if (ev->channel == ch_command) {
      const auto m = decode<arm_msgs::arm_command_t>(*ev);
      if (!m) {
        ++r.undecodable;
        continue;
      }
      const double t = time_of(m->state_sender_id, m->state_seq);
      r.last_t = std::max(r.last_t, t);
      if (!m->armed) continue;
      if (law.empty()) r.initial_law = m->law_name;
      saw_law(m->law_name, t);
      law = m->law_name;
    } else if (ev->channel == ch_status) {
      const auto m = decode<arm_msgs::controller_status_t>(*ev);
      if (!m) {
        ++r.undecodable;
        continue;
      }
      if (m->seq > status_seq) {
        status_seq = m->seq;
        r.selections_refused = m->num_refused;
        r.last_selection_refusal = m->last_refusal_reason;
        r.controller_swaps = m->num_swaps;
      }
    } else if (ev->channel == ch_lyapunov) {
      if (messages::wire::lyapunov_counts_problem(ev->data.data(),
                                                  static_cast<int>(ev->data.size()),
                                                  arm_msgs::lyapunov_report_t::getHash())) {
        ++r.undecodable;
        continue;
      }
      const auto m = decode<arm_msgs::lyapunov_report_t>(*ev);
      if (!m) {
        ++r.undecodable;
        continue;
      }
      LyapunovSample l;
      l.t = time_of(plant_session, m->state_seq);
      r.last_t = std::max(r.last_t, l.t);
      saw_law(m->law_name, l.t);
      l.v = m->v;
      l.continuous = std::isfinite(m->vdot_measured);
      l.in_trip_fallback = trip_fallback.count({plant_session, m->state_seq}) > 0;
      l.status = m->status;
      l.law = m->law_name;
      l.reason = m->reason;
      r.lyapunov.push_back(std::move(l));
    } else if (ev->channel == ch_stall) {
      const auto m = decode<arm_msgs::stall_event_t>(*ev);
      if (!m) {
        ++r.undecodable;
        continue;
      }
      r.stalls.push_back({time_of(plant_session, m->state_seq), m->reason_code, m->reason});
    } else if (ev->channel == ch_supervisor) {
      const auto m = decode<arm_msgs::supervisor_event_t>(*ev);
      if (!m) {
        ++r.undecodable;
        continue;
      }
      r.supervisor.push_back({time_of(plant_session, m->state_seq), supervisor_event_name(m->event),
                              m->law_name, m->reason});
    } else if (ev->channel == ch_estimate) {
      if (messages::wire::estimate_counts_problem(ev->data.data(),
                                                  static_cast<int>(ev->data.size()),
                                                  arm_msgs::parameter_estimate_t::getHash())) {
        ++r.undecodable;
        continue;
      }
      const auto m = decode<arm_msgs::parameter_estimate_t>(*ev);
      if (!m) {
        ++r.undecodable;
        continue;
      }
      r.estimates.push_back(
          {time_of(m->state_sender_id, m->state_seq),
           m->has_error_norm != 0 ? m->error_norm : std::numeric_limits<double>::quiet_NaN(),
           m->payload_mass, m->law_name});
    } else if (ev->channel == ch_refusal) {
      const auto m = decode<arm_msgs::refusal_t>(*ev);
      if (!m) {
        ++r.undecodable;
        continue;
      }
      if (!refusals_seen.insert({m->sender_id, m->seq}).second) continue;
      ++r.refusal_messages;
      ++r.refusals_by_node[m->node_name];
      if (m->channel == ch_command && m->field == "armed" &&
          m->reason_code == arm_msgs::refusal_t::REASON_NOT_ALLOWED) {
        ++r.rearm_refusals;
      }
      if (m->channel == ch_command && m->field == "state_seq" &&
          m->reason_code == arm_msgs::refusal_t::REASON_STALE &&
          m->reason.find("late command") != std::string::npos) {
        ++r.late_refusals;
      }
      if (r.first_refusal.empty()) {
        r.first_refusal = fmt::format("{} on {}: {}{}", m->node_name, m->channel,
                                      m->field.empty() ? "" : m->field + ": ", m->reason);
      }
    }
  }
  for (const armlog::Damage& d : file->damage()) r.damage.push_back(armlog::describe(log, d));
  // The reports on the states of each trip's stall (the one command held from the state that
  // first applied it to the trip) are as much not the law's as the fallback's: marked too.
  std::stable_sort(held.begin(), held.end(),
                   [](const Held& a, const Held& b) { return a.t < b.t; });
  for (std::size_t i = 1; i < held.size(); ++i) {
    if (held[i].trips <= held[i - 1].trips) continue;
    std::size_t j = i - 1;
    while (j > 0 && held[j - 1].command_seq == held[i - 1].command_seq) --j;
    for (auto& l : r.lyapunov) {
      if (l.t >= held[j].t - 1e-9 && l.t < held[i].t) l.in_trip_fallback = true;
    }
  }
  // Swaps: where the law changes along the sim time axis (a law selected again after another
  // is a swap again: a supervisor's hand-back).
  std::stable_sort(law_seen.begin(), law_seen.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  double last_t = 0.0;
  for (std::size_t i = 0; i < law_seen.size(); ++i) {
    if (i > 0 && law_seen[i].second != law_seen[i - 1].second) {
      r.swaps.push_back({law_seen[i].first, law_seen[i - 1].second, law_seen[i].second, last_t});
    }
    last_t = law_seen[i].first;
  }
  if (r.initial_law.empty() && !law_seen.empty()) r.initial_law = law_seen.front().second;
  return r;
}

std::vector<CertificateSummary> certificate_summary(const RunReport& r) {
  std::vector<CertificateSummary> out;
  auto entry = [&](const std::string& law) -> CertificateSummary& {
    for (auto& c : out) {
      if (c.law == law) return c;
    }
    out.push_back({});
    out.back().law = law;
    return out.back();
  };
  // In sim time order (the log's order, but for datagrams that arrived late).
  std::vector<const LyapunovSample*> sorted;
  sorted.reserve(r.lyapunov.size());
  for (const auto& l : r.lyapunov) sorted.push_back(&l);
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const LyapunovSample* a, const LyapunovSample* b) { return a->t < b->t; });
  const LyapunovSample* stretch_first = nullptr;  // the current stretch of CERT_VIOLATED
  std::int64_t stretch_n = 0;
  const LyapunovSample* prev = nullptr;
  auto close_stretch = [&](const LyapunovSample* last) {
    if (stretch_first == nullptr) return;
    CertificateSummary& c = entry(stretch_first->law);
    const double span = last->t - stretch_first->t;
    const double longest = c.longest_to - c.longest_from;
    if (span > longest || (span == longest && stretch_n > c.longest_reports)) {
      c.longest_from = stretch_first->t;
      c.longest_to = last->t;
      c.longest_reports = stretch_n;
    }
    stretch_first = nullptr;
    stretch_n = 0;
  };
  for (const LyapunovSample* l : sorted) {
    CertificateSummary& c = entry(l->law);
    const bool violated = l->status == arm_msgs::lyapunov_report_t::CERT_VIOLATED;
    if (stretch_first != nullptr && (!violated || l->law != stretch_first->law)) {
      close_stretch(prev);
    }
    if (l->status == arm_msgs::lyapunov_report_t::CERT_CERTIFIED) {
      ++c.certified;
    } else if (violated) {
      ++c.violated;
      if (c.first_violation_t < 0.0) {
        c.first_violation_t = l->t;
        c.first_violation_reason = l->reason;
      }
      if (stretch_first == nullptr) stretch_first = l;
      ++stretch_n;
    } else {
      ++c.no_certificate;  // CERT_NO_CERTIFICATE (and any other code: no claim either)
    }
    prev = l;
  }
  if (prev != nullptr) close_stretch(prev);
  return out;
}

std::string format_provenance(const Scenario& s, const RunReport& r) {
  std::string out;
  const model::RobotDescription& robot = s.robot_description;
  if (robot.actuators_assumed) {
    out += fmt::format(
        "  robot {} ({}): actuator data ASSUMED (the defaults for a bare URDF, model/README.md)\n",
        robot.model.name, robot.file.string());
  }
  if (!r.provenance) {
    out += r.provenance_malformed > 0
               ? fmt::format("  provenance: {} malformed PROVENANCE message(s), none readable\n",
                             r.provenance_malformed)
               : std::string("  provenance: none in the log\n");
    return out;
  }
  const ProvenanceSeen& p = *r.provenance;
  out += fmt::format("  provenance: lyapunov-arm {}, source revision {}{}; written by {}{}\n",
                     p.project_version, p.source_revision,
                     p.build_type.empty() ? "" : " (" + p.build_type + ")", p.writer,
                     p.run_mode.empty() ? "" : " (" + p.run_mode + ")");
  // The scenario read here against the one the log says ran.
  std::string now;
  try {
    std::ifstream in(s.file, std::ios::binary);
    if (in) {
      const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
      now = sha256_hex(text);
    }
  } catch (const std::exception&) {
    now.clear();
  }
  if (!now.empty() && now != p.scenario_sha256) {
    out += fmt::format(
        "  note: {} is not the scenario file the log ran (sha256 {} now, {} in the log, then at "
        "{}): `armlog info --texts {}` shows the one that ran\n",
        s.file, now.substr(0, 12), p.scenario_sha256.substr(0, 12), p.scenario_path, r.log);
  }
  return out;
}

std::string format_summary(const Scenario& s, const RunReport& r) {
  std::string out;
  out += fmt::format("scenario {}{}: log {} ({} events{})\n", s.name,
                     s.cites.empty() ? "" : " (" + s.cites + ")", r.log, r.events,
                     r.undecodable > 0 ? fmt::format(", {} undecodable", r.undecodable) : "");
  for (const std::string& d : r.damage) {
    out += fmt::format("  {}; this report covers the events before it\n", d);
  }
  out += format_provenance(s, r);
  if (r.last_t < 0.0) {
    out += fmt::format("  no {}/ARM_STATE in the log (another --prefix?)\n", s.channel_prefix());
  } else {
    out += fmt::format("  states: {} logged from t = {:.3f} s to {:.3f} s\n", r.states, r.first_t,
                       r.final_state_t);
    const auto target = s.final_set_point();
    if (const auto objective = s.final_objective();
        objective && objective->goal_kind != task::GoalKind::kNone &&
        r.final_q.size() == static_cast<std::size_t>(s.dof())) {
      task::ObjectiveData data(s.robot_description.model, *objective);
      task::evaluate(s.robot_description.model, *objective, data,
                     Eigen::Map<const Eigen::VectorXd>(r.final_q.data(), s.dof()));
      out += fmt::format("  final goal error {:.3g} (objective {}), |qd| = {:.3g} rad/s\n",
                         data.goal_error, objective->id, report_vectors::norm(r.final_qd));
    } else if (!target.empty()) {
      out += fmt::format("  final error |q - q_set| = {:.3g} rad (q_set {}), |qd| = {:.3g} rad/s\n",
                         report_vectors::distance(r.final_q, target), vec(target),
                         report_vectors::norm(r.final_qd));
    } else {
      out += fmt::format("  final q {}, |qd| = {:.3g} rad/s\n", vec(r.final_q),
                         report_vectors::norm(r.final_qd));
    }
    out += fmt::format("  peak torque {:.4g} N m (joint {} at t = {:.3f} s)\n", r.peak_torque,
                       r.peak_joint, r.peak_t);
  }
  out += fmt::format("  law: {}", r.initial_law.empty() ? "none (unarmed)" : r.initial_law);
  for (const auto& w : r.swaps) out += fmt::format(", t = {:.3f} s -> {}", w.t, w.to);
  out += fmt::format(" ({} swaps)\n", r.swaps.size());
  out += fmt::format("  refusals: {} messages", r.refusal_messages);
  for (const auto& [node, n] : r.refusals_by_node) out += fmt::format(", {} from {}", n, node);
  out += fmt::format("; selections refused {}\n", r.selections_refused);
  if (!r.first_refusal.empty()) out += fmt::format("  first refusal: {}\n", r.first_refusal);
  if (r.watchdog_trips > 0) {
    out += fmt::format(
        "  watchdog trips: {} ({} commands refused by the re-arm rule; last state {} "
        "the fallback)\n",
        r.watchdog_trips, r.rearm_refusals, r.final_in_fallback ? "in" : "out of");
  }
  if (r.late_refusals > 0) {
    out += fmt::format("  late commands refused by the plant (--max-command-age): {}\n",
                       r.late_refusals);
  }
  for (const auto& st : r.stalls)
    out += fmt::format("  stall at t = {:.3f} s: {}\n", st.t, st.reason);
  for (const auto& d : r.supervisor) {
    out += fmt::format("  supervisor at t = {:.3f} s: {}{}: {}\n", d.t, d.name,
                       d.law.empty() ? "" : " -> " + d.law, d.reason);
  }
  if (!r.estimates.empty()) {
    const EstimateSeen& a = r.estimates.front();
    const EstimateSeen& b = r.estimates.back();
    out += fmt::format(
        "  parameter estimate ({}): {} reports, error norm {:.4g} at t = {:.3f} s, {:.4g} at t = "
        "{:.3f} s (payload {} kg)\n",
        b.law, r.estimates.size(), a.error_norm, a.t, b.error_norm, b.t, b.payload_mass);
  }
  const auto certificates = certificate_summary(r);
  if (certificates.empty()) {
    out += fmt::format("  certificate: no {}/LYAPUNOV reports in the log\n", s.channel_prefix());
  }
  for (const auto& c : certificates) {
    out += fmt::format("  certificate of {}: {} certified, {} no certificate, {} violated\n", c.law,
                       c.certified, c.no_certificate, c.violated);
    if (c.violated == 0) continue;
    out += fmt::format("    first violation at t = {:.4f} s: {}\n", c.first_violation_t,
                       c.first_violation_reason);
    out +=
        fmt::format("    longest violated stretch: {:.4f} s, t = {:.4f} to {:.4f} s ({} reports)\n",
                    c.longest_to - c.longest_from, c.longest_from, c.longest_to, c.longest_reports);
  }
  if (r.selections_refused > 0 && !r.last_selection_refusal.empty()) {
    out += fmt::format("  last refused selection: {}\n", r.last_selection_refusal);
  }
  out += fmt::format("  {:<34} {:>20} {:>8} {:>8} {:>6} {:>8}\n", "channel (in the log)", "sender",
                     "sent", "logged", "lost", "re-sent");
  for (const auto& [channel, senders] : r.channels) {
    for (const auto& [sender, st] : senders) {
      out += fmt::format("  {:<34} {:>20} {:>8} {:>8} {:>6} {:>8}\n", channel, sender, st.sent(),
                         st.unique, st.lost(), st.resent());
    }
  }
  return out;
}

}  // namespace arm::launch
