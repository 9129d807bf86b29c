// The body of a LYAPUNOV report: the active law's V and predicted V' at a state, the measured V'
// and its check (LyapunovMonitor), the law's envelope of the current segment (Theorem 2,
// Theorem 4 with Proposition 5, eq. 26; sec. 2.2.2, eqs. 6-8), the rest detector (Theorem 3,
// eq. 5: LaSalle's only rest is q_d) and the judgement (judge_certificate, certificate.hpp).
// Pure: no bus; the controller core fills the header fields (time, ids, seqs) and publishes.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "arm/controller/certificate.hpp"
#include "arm/controller/control_law.hpp"
#include "arm/controller/lyapunov_monitor.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"

namespace arm::controller {

/// The plant's flags as the certificate reads them, from arm_state_t's arm_flags and joint_flags.
PlantFlags plant_flags(int arm_flags, const std::vector<std::int32_t>& joint_flags);

/// What a report needs besides the law, the state and the reference.
struct LyapunovReportInputs {
  double sim_time = 0.0;               ///< [s] the state's sim time (the monitor's clock)
  std::int64_t utime = 0;              ///< [us] the state's time (the envelope's clock)
  bool restart = false;                ///< V is not differenced across this report (a new segment)
  PlantFlags plant;                    ///< the state's flags
  bool stepped_reference = false;      ///< the reference is held in steps (rule 2)
  double reference_speed_bound = 0.0;  ///< [rad/s] Theorem 4's delta_0; 0 for a set point
};

class LyapunovReporter {
 public:
  /// `disturbance_bound` [rad/s^2]: |d| of sec. 2.2.2's envelope; `domain_radius` [rad, rad/s]:
  /// the domain a law's envelope needs.
  LyapunovReporter(const LyapunovMonitorOptions& monitor, const RestDetectorOptions& rest,
                   double disturbance_bound, double domain_radius);

  /// Fills the body of `m` (law_name, citation, v_unit, v, V', tolerance, error norm, q_d, q_d',
  /// envelope, status, reason) for `law` at `state` following `reference`; returns the status.
  CertificateStatus report(ControlLaw& law, const JointState& state, const Reference& reference,
                           const LyapunovReportInputs& sample, arm_msgs::lyapunov_report_t& m);
  /// After a certificate guard trip: V' and the envelope start again (the rest does not).
  void restart_segment();

 private:
  LyapunovMonitor monitor_;
  RestDetector rest_;
  double disturbance_bound_;
  double domain_radius_;
  std::optional<CertificateEnvelope> envelope_;  // of the current segment
  std::int64_t envelope_start_utime_ = 0;
  bool envelope_due_ = true;  // V' must not be differenced across the next report
};

}  // namespace arm::controller
