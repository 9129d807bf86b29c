// A run's report against its scenario's expect: section (check_expectations): one CheckResult per
// expectation, with what was measured.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "arm/task/objective.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "run_report.hpp"
#include "run_report_vectors.hpp"

namespace arm::launch {

namespace {

bool in_window(const Window& w, double t) {
  return t >= w.from - 1e-9 && (w.to < 0.0 || t <= w.to + 1e-9);
}

// One expect.certificate rule against one law's summary; "" if met, else why not.
std::string certificate_rule_fails(const CertificateRule& rule, const CertificateSummary& c) {
  if (rule.violations_max) {
    if (c.violated <= *rule.violations_max) return "";
    return fmt::format("{}: {} violations (at most {})", c.law, c.violated, *rule.violations_max);
  }
  if (c.violated == 0) return fmt::format("{}: no violation", c.law);
  if (c.first_violation_t < *rule.violation_after - 1e-9) {
    return fmt::format("{}: first violation at t = {:.4f} s, before {} s", c.law,
                       c.first_violation_t, *rule.violation_after);
  }
  if (rule.violation_before && c.first_violation_t > *rule.violation_before + 1e-9) {
    return fmt::format("{}: first violation at t = {:.4f} s, after {} s", c.law,
                       c.first_violation_t, *rule.violation_before);
  }
  return "";
}

std::string certificate_rule_text(const CertificateRule& rule) {
  if (rule.violations_max) return fmt::format("violations_max {}", *rule.violations_max);
  return fmt::format(
      "expect_violation after {} s{}", *rule.violation_after,
      rule.violation_before ? fmt::format(" and by {} s", *rule.violation_before) : std::string());
}

std::string certificate_counts(const CertificateSummary& c) {
  std::string out = fmt::format("{}: {} certified, {} no certificate, {} violated", c.law,
                                c.certified, c.no_certificate, c.violated);
  if (c.violated > 0) out += fmt::format(", first at t = {:.4f} s", c.first_violation_t);
  return out;
}

void check_certificate(const CertificateExpectation& x, const std::vector<CertificateSummary>& all,
                       std::vector<CheckResult>& out) {
  for (const auto& named : x.laws) {
    const std::string& law = named.first;
    const CertificateRule& rule = named.second;
    CheckResult c;
    c.name = fmt::format("certificate of {}: {}", law, certificate_rule_text(rule));
    const auto it = std::find_if(all.begin(), all.end(),
                                 [&](const CertificateSummary& a) { return a.law == law; });
    if (it == all.end()) {
      c.detail = fmt::format("no LYAPUNOV report of {} (was it in force?)", law);
    } else {
      const std::string why = certificate_rule_fails(rule, *it);
      c.pass = why.empty();
      c.detail = why.empty() ? certificate_counts(*it) : why + "; " + certificate_counts(*it);
    }
    out.push_back(c);
  }
  if (!x.every) return;
  CheckResult c;
  c.name = fmt::format("certificate: {} ({})", certificate_rule_text(*x.every),
                       x.laws.empty() ? "every law" : "every other law");
  std::string why, counts;
  int n = 0;
  for (const auto& a : all) {
    const bool named =
        std::any_of(x.laws.begin(), x.laws.end(), [&](const auto& l) { return l.first == a.law; });
    if (named) continue;
    ++n;
    const std::string w = certificate_rule_fails(*x.every, a);
    if (!w.empty()) why += (why.empty() ? "" : "; ") + w;
    counts += (counts.empty() ? "" : "; ") + certificate_counts(a);
  }
  if (all.empty()) {
    c.detail = "no LYAPUNOV reports in the log";
  } else if (n == 0) {
    c.pass = true;
    c.detail = "no other law reported";
  } else {
    c.pass = why.empty();
    c.detail = why.empty() ? counts : why + " (" + counts + ")";
  }
  out.push_back(c);
}

// How much the plant's sim time fell behind the state clock between its start and sim time t:
// the largest state-clock offset before t minus the smallest (zero in lockstep).
double clock_lag_before(const RunReport& r, double t) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& [sim_t, offset] : r.clock_offsets) {
    if (sim_t > t) break;
    lo = std::min(lo, offset);
    hi = std::max(hi, offset);
  }
  return hi > lo ? hi - lo : 0.0;
}

}  // namespace

std::vector<CheckResult> check_expectations(const Scenario& s, const RunReport& r) {
  std::vector<CheckResult> out;
  const Expectations& e = s.expect;
  const double end = s.duration;
  if (!r.damage.empty()) {  // only a damaged log gets this check: a clean one keeps its count
    CheckResult c;
    c.name = "the log is undamaged";
    c.pass = false;
    c.detail = r.damage.front();
    out.push_back(c);
  }
  {
    CheckResult c;
    c.name = fmt::format("the run reached its duration ({} s)", end);
    // Half a step of slack, or 50 ms for a log that lost its last datagrams (arm-logger keeps
    // what it has received; lcm-logger, used before, once lost the last 67 ms). The launcher
    // checks the plant's exit status, which says it ran to its duration, separately.
    c.pass = r.last_t >= end - std::max(0.5 * r.dt, 0.05);
    c.detail = r.last_t < 0.0 ? fmt::format("no {}/ARM_STATE in the log", s.channel_prefix())
                              : fmt::format(
                                    "last evidence at t = {:.4f} s, last logged state at "
                                    "{:.4f} s, {} states",
                                    r.last_t, r.final_state_t, r.states);
    out.push_back(c);
  }
  const std::vector<double> target = s.final_set_point();
  const double error = report_vectors::distance(r.final_q, target);
  if (e.final_error_below) {
    CheckResult c;
    c.name = fmt::format("final_error_below {} rad", *e.final_error_below);
    c.pass = !r.final_q.empty() && error < *e.final_error_below;
    c.detail = fmt::format("|q - q_set| = {:.3g} rad", error);
    out.push_back(c);
  }
  if (e.final_error_above) {
    CheckResult c;
    c.name = fmt::format("final_error_above {} rad", *e.final_error_above);
    c.pass = !r.final_q.empty() && error > *e.final_error_above;
    c.detail = fmt::format("|q - q_set| = {:.3g} rad", error);
    out.push_back(c);
  }
  if (e.final_speed_below) {
    CheckResult c;
    c.name = fmt::format("final_speed_below {} rad/s", *e.final_speed_below);
    c.pass = !r.final_qd.empty() && report_vectors::norm(r.final_qd) < *e.final_speed_below;
    c.detail = fmt::format("|qd| = {:.3g} rad/s", report_vectors::norm(r.final_qd));
    out.push_back(c);
  }
  if (e.peak_torque_below) {
    CheckResult c;
    c.name = fmt::format("peak_torque_below {} N m", *e.peak_torque_below);
    c.pass = r.peak_torque < *e.peak_torque_below;
    c.detail = fmt::format("peak |tau_applied| = {:.4g} N m", r.peak_torque);
    out.push_back(c);
  }
  if (e.peak_torque_above) {
    CheckResult c;
    c.name = fmt::format("peak_torque_above {} N m", *e.peak_torque_above);
    c.pass = r.peak_torque > *e.peak_torque_above;
    c.detail = fmt::format("peak |tau_applied| = {:.4g} N m", r.peak_torque);
    out.push_back(c);
  }
  if (e.max_refusals) {
    CheckResult c;
    // With recoverable trips, the re-arm rule's refusals are the trips' (checked below), and the
    // late-command refusals are what the same stalls do before a trip (a controller that was not
    // scheduled answers old states; the plant refuses them by design): neither is counted.
    const std::int64_t exempt =
        e.recoverable_watchdog_trips ? r.rearm_refusals + r.late_refusals : 0;
    const std::int64_t n = r.refusal_messages - exempt + r.selections_refused;
    c.name = fmt::format("max_refusals {}", *e.max_refusals);
    c.pass = n <= *e.max_refusals;
    c.detail = fmt::format("{} refusal messages{}, {} selections refused{}", r.refusal_messages,
                           exempt > 0 ? fmt::format(" ({} of them by the re-arm rule and {} as "
                                                    "late commands, with recoverable watchdog "
                                                    "trips allowed: not counted)",
                                                    r.rearm_refusals, r.late_refusals)
                                      : "",
                           r.selections_refused,
                           r.first_refusal.empty() ? "" : "; first: " + r.first_refusal);
    out.push_back(c);
  }
  if (e.recoverable_watchdog_trips) {
    CheckResult c;
    c.name = fmt::format("recoverable_watchdog_trips {} (each left by a re-arm)",
                         *e.recoverable_watchdog_trips);
    // The plant leaves a fallback only by a re-arm (plant_command_gate_test, tests/safety), so a
    // run whose last state is out of the fallback left every trip by one.
    c.pass = r.watchdog_trips <= *e.recoverable_watchdog_trips &&
             !(r.watchdog_trips > 0 && r.final_in_fallback);
    c.detail = fmt::format(
        "{} watchdog trips, the last state {} the fallback, {} commands refused "
        "by the re-arm rule",
        r.watchdog_trips, r.final_in_fallback ? "in" : "out of", r.rearm_refusals);
    out.push_back(c);
  }
  if (e.swaps) {
    CheckResult c;
    const double window = e.swap_window > 0.0 ? e.swap_window : r.dt;
    std::string want, got;
    for (const auto& w : *e.swaps)
      want += fmt::format("{}{}{}", want.empty() ? "" : ", ", w.law,
                          std::isfinite(w.at) ? fmt::format(" at {} s", w.at) : "");
    for (const auto& g : r.swaps)
      got += fmt::format("{}{} at {:.4f} s", got.empty() ? "" : ", ", g.to, g.t);
    c.name = fmt::format("swaps [{}] (each within {} s)", want.empty() ? "none" : want, window);
    std::string lag_note;
    c.pass = e.swaps->size() == r.swaps.size();
    for (std::size_t i = 0; c.pass && i < r.swaps.size(); ++i) {
      const auto& w = (*e.swaps)[i];
      const auto& g = r.swaps[i];
      // lockstep: exactly the first state at or after `at` (one step of slack); realtime
      // (swap_window given): within the window on either side, since the request's wall time
      // was converted from sim time while the realtime loop's lag drifts by a step or so.
      const double early = e.swap_window > 0.0 ? e.swap_window : 1e-9;
      if (!std::isfinite(w.at)) {
        c.pass = g.to == w.law;  // no time given: the order alone
      } else if (e.swap_window > 0.0) {
        // armctl converts `at` into the state clock (wall time) once, when it sends; a plant
        // that fell behind real time after that reaches the wall-clock instant at a sim time
        // earlier by what it lost, which the states' clock offsets show.
        const double lag = clock_lag_before(r, g.t);
        lag_note +=
            lag > window ? fmt::format("{}{:.4f} s", lag_note.empty() ? "" : ", ", lag) : "";
        c.pass = g.to == w.law && g.t >= w.at - early - lag && g.t <= w.at + window + 1e-9;
      } else {
        // Lockstep: the evidence must bracket the requested time (the old law last seen before
        // it, the new one first seen at or after it) and the new law must show within 50 ms:
        // the logger may drop datagrams, so the very first command of the new law can be
        // missing from the log while the bracket still pins the cycle.
        c.pass = g.to == w.law && g.last_from < w.at - 1e-9 && g.t >= w.at - 1e-9 &&
                 g.t <= w.at + std::max(window, 0.05) + 1e-9;
      }
    }
    std::string brackets;
    for (const auto& g : r.swaps)
      brackets +=
          fmt::format("{}{} last at {:.4f} s", brackets.empty() ? "" : ", ", g.from, g.last_from);
    c.detail = fmt::format("first seen: [{}]; old law last seen: [{}]{}",
                           got.empty() ? "none" : got, brackets.empty() ? "none" : brackets,
                           lag_note.empty() ? ""
                                            : fmt::format("; the plant fell behind real time by "
                                                          "[{}] before them (allowed for)",
                                                          lag_note));
    out.push_back(c);
  }
  if (e.lyapunov_non_increasing) {
    const Window& w = *e.lyapunov_non_increasing;
    CheckResult c;
    c.name =
        fmt::format("lyapunov_non_increasing from {} s to {} (rise per step <= {} V(from))", w.from,
                    w.to < 0 ? std::string("the end") : fmt::format("{} s", w.to), w.tolerance);
    double v0 = std::numeric_limits<double>::quiet_NaN(), worst = 0.0, worst_t = 0.0;
    std::size_t n = 0;
    const LyapunovSample* prev = nullptr;
    const bool skip_trips = e.recoverable_watchdog_trips.has_value();
    for (const auto& l : r.lyapunov) {
      if (!in_window(w, l.t) || (skip_trips && l.in_trip_fallback)) {
        prev = nullptr;
        continue;
      }
      if (std::isnan(v0)) v0 = l.v;
      if (prev != nullptr && l.continuous && prev->law == l.law) {
        ++n;
        if (l.v - prev->v > worst) {
          worst = l.v - prev->v;
          worst_t = l.t;
        }
      }
      prev = &l;
    }
    const double allowed = w.tolerance * (std::isfinite(v0) ? v0 : 0.0);
    c.pass = n > 0 && worst <= allowed;
    c.detail = n == 0 ? "no LYAPUNOV reports in the window"
                      : fmt::format(
                            "{} steps, V(from) = {:.4g}, largest rise {:.3g} at t = {:.4f} s "
                            "(allowed {:.3g})",
                            n, v0, worst, worst_t, allowed);
    out.push_back(c);
  }
  if (e.final_goal_error_below) {
    CheckResult c;
    const auto objective = s.final_objective();
    c.name = fmt::format("final_goal_error_below {}", *e.final_goal_error_below);
    if (r.final_q.size() != static_cast<std::size_t>(s.dof())) {
      c.detail = "no final state";
    } else {
      task::ObjectiveData data(s.robot_description.model, *objective);
      task::evaluate(s.robot_description.model, *objective, data,
                     Eigen::Map<const Eigen::VectorXd>(r.final_q.data(), s.dof()));
      c.pass = data.goal_error < *e.final_goal_error_below;
      c.detail = fmt::format("goal error {:.4g} at t = {:.3f} s (objective {})", data.goal_error,
                             r.final_state_t, objective->id);
    }
    out.push_back(c);
  }
  if (e.stalls) {
    CheckResult c;
    std::string want, got;
    for (const auto& w : *e.stalls) want += (want.empty() ? "" : ", ") + w;
    for (const auto& st : r.stalls)
      got += fmt::format("{}{} at {:.3f} s", got.empty() ? "" : ", ",
                         stall_reason_name(st.reason_code), st.t);
    c.name = fmt::format("stalls [{}]", want);
    c.pass = r.stalls.size() == e.stalls->size();
    for (std::size_t i = 0; c.pass && i < r.stalls.size(); ++i)
      c.pass = stall_reason_name(r.stalls[i].reason_code) == (*e.stalls)[i];
    c.detail = got.empty() ? "no stall events" : got;
    if (!r.stalls.empty()) c.detail += "; first: " + r.stalls.front().reason;
    out.push_back(c);
  }
  if (e.supervisor) {
    CheckResult c;
    std::string want, got;
    for (const auto& w : *e.supervisor) want += (want.empty() ? "" : ", ") + w;
    for (const auto& d : r.supervisor)
      got += fmt::format("{}{} at {:.3f} s", got.empty() ? "" : ", ", d.name, d.t);
    c.name = fmt::format("supervisor [{}]", want);
    c.pass = r.supervisor.size() == e.supervisor->size();
    for (std::size_t i = 0; c.pass && i < r.supervisor.size(); ++i)
      c.pass = r.supervisor[i].name == (*e.supervisor)[i];
    c.detail = got.empty() ? "no supervisor events" : got;
    out.push_back(c);
  }
  if (e.parameter_error_falls) {
    const ParameterErrorFall& f = *e.parameter_error_falls;
    CheckResult c;
    c.name = fmt::format("parameter_error_falls after {} s to {} of its peak", f.after, f.factor);
    double peak = 0.0, peak_t = 0.0, last = std::numeric_limits<double>::quiet_NaN();
    for (const auto& m : r.estimates) {
      if (m.t <= f.after || !std::isfinite(m.error_norm)) continue;
      if (m.error_norm > peak) {
        peak = m.error_norm;
        peak_t = m.t;
      }
      last = m.error_norm;
    }
    c.pass = peak > 0.0 && std::isfinite(last) && last <= f.factor * peak;
    c.detail = peak > 0.0 ? fmt::format("peak {:.4g} at t = {:.3f} s, last {:.4g} ({:.3f} of it)",
                                        peak, peak_t, last, last / peak)
                          : std::string("no PARAMETER_ESTIMATE with a truth after that time");
    out.push_back(c);
  }
  if (e.certified) {
    const Window& w = *e.certified;
    CheckResult c;
    c.name = fmt::format("certified from {} s to {}", w.from,
                         w.to < 0 ? std::string("the end") : fmt::format("{} s", w.to));
    std::size_t n = 0;
    const LyapunovSample* bad = nullptr;
    for (const auto& l : r.lyapunov) {
      if (!in_window(w, l.t)) continue;
      if (e.recoverable_watchdog_trips && l.in_trip_fallback) continue;
      ++n;
      if (l.status != arm_msgs::lyapunov_report_t::CERT_CERTIFIED && bad == nullptr) bad = &l;
    }
    c.pass = n > 0 && bad == nullptr;
    c.detail = n == 0           ? "no LYAPUNOV reports in the window"
               : bad == nullptr ? fmt::format("{} reports, all CERT_CERTIFIED", n)
                                : fmt::format("not certified at t = {:.4f} s ({}): {}", bad->t,
                                              bad->law, bad->reason);
    out.push_back(c);
  }
  if (e.certificate) check_certificate(*e.certificate, certificate_summary(r), out);
  return out;
}

}  // namespace arm::launch
