// The certificate guard: decides when a law whose Lyapunov certificate fails must be replaced by
// a law that holds the arm. A pure class, no bus: the controller node feeds it the status, error
// and envelope bound of each LYAPUNOV report (after the node has judged the certificate) and, when
// it trips, swaps to the guard law through its LawSwitch, holding the position of that state.
//
//   CertificateGuard guard(options);               // checked: certificate_guard_problem()
//   if (auto trip = guard.update(sample)) ...       // once, at the report that trips it
//
// Rules, in order, for each report while the guard watches:
//   1. envelope exit (options.envelope): error_norm > error_bound, both finite, trips at once,
//      whatever the status (the envelope of Theorem 2/4 is where the law's proof puts the arm;
//      an arm outside it is not where the law said it would be, saturated or not);
//   2. CertificateStatus::kViolated adds one to the run of violations; a run of
//      options.violations trips;
//   3. kCertified ends the run (starts it again at 0); kNoCertificate neither counts nor ends
//      it (the law claims nothing there, e.g. a saturated torque between two violations).
// restart() ends the run too (the node calls it when another law is swapped in: a new law, a new
// certificate). Once tripped the guard stays tripped (latched): it never asks to swap back, and
// update() returns nothing more.
#pragma once

#include <limits>
#include <optional>
#include <string>

#include "arm/controller/certificate.hpp"  // CertificateStatus
#include "arm/controller/control_law.hpp"
#include "arm/controller/registry.hpp"

namespace arm::controller {

struct CertificateGuardOptions {
  std::string law = "pd_gravity";  ///< guard law (registry name); it must follow a joint set point
  ParameterValues gains;           ///< its parameters; absent ones take the law's defaults
  int violations = 10;             ///< [reports] consecutive CERT_VIOLATED reports that trip (>= 1)
  bool envelope = true;            ///< trip when |e| leaves the envelope (error_bound)
  /// [N m] per joint: largest change of command the guard's swap may cause (> 0; +inf: none).
  /// A swap refused for it is asked again at every report until it is taken.
  double max_torque_jump = std::numeric_limits<double>::infinity();
};

/// Why `options` cannot guard a law of the robot in `context` (the law is not in `registry`, its
/// gains are refused, it ignores the joint set point, a count or bound is out of range), or
/// nullopt. The text names the option (`what`, e.g. "--guard" or "controller.guard") and the
/// known laws. `registry`: the laws the controller may swap to (with plugins, theirs too).
std::optional<std::string> certificate_guard_problem(const CertificateGuardOptions& options,
                                                     const ControlContext& context,
                                                     const std::string& what = "guard",
                                                     const Registry& registry = default_registry());

/// One report as the guard reads it.
struct GuardSample {
  double time = 0.0;  ///< [s] state time of the report
  std::string law;    ///< the law reporting
  CertificateStatus status = CertificateStatus::kNoCertificate;
  std::string reason;  ///< the report's reason ("" when certified)
  double error_norm = std::numeric_limits<double>::quiet_NaN();   ///< |e| (law-defined)
  double error_bound = std::numeric_limits<double>::quiet_NaN();  ///< envelope at this state
};

enum class TripCause { kViolations = 1, kEnvelope = 2 };

struct GuardTrip {
  TripCause cause = TripCause::kViolations;
  double time = 0.0;  ///< [s] state time of the report that tripped it
  std::string law;    ///< the law that was guarded
  std::string text;   ///< why, for a person: the rule, the law, the numbers, the last reason
};

class CertificateGuard {
 public:
  /// Throws std::invalid_argument if violations < 1 or max_torque_jump is not > 0 (the law is
  /// checked against a robot by certificate_guard_problem()).
  explicit CertificateGuard(CertificateGuardOptions options);

  /// The guard's decision on one report: the trip, at the report that trips it; else nullopt.
  std::optional<GuardTrip> update(const GuardSample& sample);
  /// Another law took over: the run of violations starts again (no effect once tripped).
  void restart() { run_ = 0; }

  [[nodiscard]] bool tripped() const { return trip_.has_value(); }
  [[nodiscard]] const std::optional<GuardTrip>& trip() const { return trip_; }
  [[nodiscard]] int run() const { return run_; }  ///< current run of CERT_VIOLATED reports
  [[nodiscard]] const CertificateGuardOptions& options() const { return options_; }

 private:
  CertificateGuardOptions options_;
  std::optional<GuardTrip> trip_;
  int run_ = 0;
};

}  // namespace arm::controller
