// What a run did, read back from its LCM log (lcm-logger's format): the final state, peak torque,
// law swaps, refusals, the Lyapunov reports, and messages per channel and sender (seq gaps are
// messages the logger did not get). Then the scenario's expect: checks against it. Used by
// arm-scenario report (the launcher's summary) and by the end-to-end tests.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "arm/launch/scenario.hpp"

namespace arm::launch {

struct ChannelSenderStats {
  std::int64_t events = 0;      ///< events in the log
  std::int64_t unique = 0;      ///< distinct seqs
  std::int64_t first_seq = -1;  ///< lowest seq seen
  std::int64_t last_seq = -1;   ///< highest seq seen
  [[nodiscard]] std::int64_t sent() const { return last_seq - first_seq + 1; }
  [[nodiscard]] std::int64_t lost() const { return sent() - unique; }
  [[nodiscard]] std::int64_t resent() const { return events - unique; }
};

struct SwapSeen {
  double t = 0.0;  ///< [s] sim time of the earliest logged evidence of the new law
  std::string from, to;
  double last_from = 0.0;  ///< [s] sim time of the latest logged evidence of the old law
};

struct LyapunovSample {
  double t = 0.0;  ///< [s] sim time
  double v = 0.0;
  bool continuous = false;  ///< vdot_measured finite: no swap, reset or reference change before it
  bool in_trip_fallback =
      false;  ///< it answers a logged state in the fallback (a trip's or start-up's)
  int status = 0;
  std::string law, reason;
};

struct StallSeen {
  double t = 0.0;       ///< [s] sim time of the state the stall was declared at
  int reason_code = 0;  ///< stall_event_t.STALL_*
  std::string reason;
};

/// A decision of the planner's supervisor (supervisor_event_t).
struct SupervisorSeen {
  double t = 0.0;    ///< [s] sim time of the newest state the supervisor had seen
  std::string name;  ///< "task", "stall_planned", "plan_failed", "near_goal", "stall_ignored"
  std::string law;   ///< selected ("" = none)
  std::string reason;
};

/// One parameter_estimate_t (PARAMETER_ESTIMATE).
struct EstimateSeen {
  double t = 0.0;           ///< [s] sim time of the state it follows
  double error_norm = 0.0;  ///< NaN without a truth
  double payload_mass = 0.0;
  std::string law;
};

/// "task", "stall_planned", ... for a supervisor_event_t event code ("unknown" otherwise).
std::string supervisor_event_name(int code);

/// "local_minimum", "singularity", "no_progress", "other" for a stall_event_t reason code.
std::string stall_reason_name(int code);

/// The log's provenance_t (what ran), as far as the report uses it.
struct ProvenanceSeen {
  std::string writer, run_mode, project_version, source_revision, build_type;
  std::string scenario_path, scenario_sha256, robot_path, robot_sha256;
  bool actuators_assumed = false;
};

struct RunReport {
  std::string log;
  /// the first provenance_t of the log (any prefix: with --arms it is on the scenario's own)
  std::optional<ProvenanceSeen> provenance;
  std::int64_t provenance_malformed = 0;  ///< PROVENANCE events that did not decode
  std::int64_t events = 0;
  std::int64_t undecodable = 0;  ///< events on a known channel that did not decode
  /// armlog::describe() of where the log is damaged (reading stopped there); empty if it is not
  std::vector<std::string> damage;
  std::map<std::string, std::map<std::int64_t, ChannelSenderStats>> channels;
  std::int64_t states = 0;      ///< distinct states of the last plant session
  double first_t = 0.0;         ///< [s] sim time of the first logged state
  double final_state_t = -1.0;  ///< [s] of the last logged state (final_q, final_qd)
  double last_t = -1.0;         ///< [s] latest sim time any message shows (state, command, report)
  std::vector<double> final_q, final_qd;
  double peak_torque = 0.0;  ///< [N m] largest |tau_applied|
  int peak_joint = -1;
  double peak_t = 0.0;
  std::string initial_law;  ///< law of the first armed command
  std::vector<SwapSeen> swaps;
  /// (sim time [s], state clock minus sim time [s]) of each state of the last plant session: in
  /// realtime how far the plant's sim time fell behind the wall clock (constant unless the loop
  /// fell behind and skipped ahead); zero in lockstep.
  std::vector<std::pair<double, double>> clock_offsets;
  std::int64_t refusal_messages = 0;
  /// of them, the plant's refusals of armed commands by the re-arm rule (field "armed",
  /// REASON_NOT_ALLOWED: the command answers a state from before the fallback engaged)
  std::int64_t rearm_refusals = 0;
  /// of them, the plant's refusals of late commands (field "state_seq", REASON_STALE: the command
  /// answers a state published more than the plant's --max-command-age ago)
  std::int64_t late_refusals = 0;
  std::int64_t watchdog_trips = 0;  ///< the last plant session's num_watchdog_trips (largest seen)
  bool final_in_fallback = false;   ///< the last logged state shows ARM_FLAG_WATCHDOG_FALLBACK
  std::map<std::string, std::int64_t> refusals_by_node;
  std::string first_refusal;            ///< "arm-plant on x/ARM_COMMAND: field: reason"
  std::int64_t selections_refused = 0;  ///< the controller's last status' num_refused
  std::string last_selection_refusal;
  std::int64_t controller_swaps = -1;  ///< the controller's last status' num_swaps; -1: no status
  std::vector<LyapunovSample> lyapunov;
  std::vector<StallSeen> stalls;
  std::vector<SupervisorSeen> supervisor;
  std::vector<EstimateSeen> estimates;
  double dt = 1e-3;  ///< [s] the plant's step (from the scenario)
};

/// What one law's certificate said over the run: its LYAPUNOV reports by status, the first
/// violation, and the longest stretch of consecutive CERT_VIOLATED reports (no report of another
/// status or law between them).
struct CertificateSummary {
  std::string law;
  std::int64_t certified = 0, no_certificate = 0, violated = 0;
  double first_violation_t = -1.0;  ///< [s] sim time; < 0: none
  std::string first_violation_reason;
  double longest_from = 0.0, longest_to = 0.0;  ///< [s] first and last report of the stretch
  std::int64_t longest_reports = 0;             ///< its reports; 0: no violation
};

/// One entry per law in force (that sent a LYAPUNOV report), in the order they first reported.
std::vector<CertificateSummary> certificate_summary(const RunReport& r);

/// Reads the log. Throws ScenarioError if it cannot be opened.
/// Reads the log with armlog's checked reader (tools/armlog/log_reader.hpp) up to its end or to
/// the first damage, which goes to `damage`. Throws ScenarioError if it cannot be opened or is
/// not a regular file.
RunReport read_run(const Scenario& s, const std::string& log);

struct CheckResult {
  std::string name;  ///< "final_error_below 0.001 rad"
  bool pass = false;
  std::string detail;  ///< what was measured
};

/// Evaluates the scenario's expect: section (plus "the run reached its duration", and for a
/// damaged log a failed "the log is undamaged").
std::vector<CheckResult> check_expectations(const Scenario& s, const RunReport& r);

/// The human summary: final error, peak torque, swaps, refusals, messages per channel, log path.
std::string format_summary(const Scenario& s, const RunReport& r);
/// The summary's lines on what ran: the log's provenance (build, writer, run mode; a note when
/// the scenario file read now is not the one the log ran) and, for a bare URDF robot, that its
/// actuator data are ASSUMED.
std::string format_provenance(const Scenario& s, const RunReport& r);

}  // namespace arm::launch
