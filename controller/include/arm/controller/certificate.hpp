// The on-line certificate's judgement as a pure function, no bus: what the controller node
// publishes on <prefix>/LYAPUNOV (certified, no certificate, violated) from the law's report, the
// LyapunovMonitor's verdict, the law's envelope, the plant's flags and the RestDetector. The node
// gathers these each report and publishes the judgement; tests call it directly.
//
// The rules, in order (the first that applies decides):
//  1. the plant's flags withdraw any certificate: a saturated joint (the applied torque is not
//     the law's), a hard stop (an outside force), the watchdog fallback (the law is not in
//     control): no certificate, naming the flag;
//  2. a reference held in steps (hold interpolation with more than one distinct knot) is not
//     continuously differentiable: Theorem 4 does not apply and a set-point certificate would
//     restart at each step: no certificate, saying so;
//  3. the law claims its certificate and the monitor saw V' exceed the prediction: violated;
//  4. the law has an envelope and |e| is outside it: violated;
//  5. the law claims a set-point certificate (Theorem 3, eq. 5: LaSalle's only rest is q_d) and
//     the arm has been at rest away from q_d (RestDetector): violated, with the rest error;
//  6. the law's claim or a valid envelope: certified;
//  7. otherwise no certificate, with the law's reason.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/control_law.hpp"
#include "arm/controller/lyapunov_monitor.hpp"

namespace arm::controller {

/// When a set-point law's arm is "at rest away from its set point". Defaults, and why:
///  - speed 1e-3 rad/s: the largest |q'_j| at rest; a plant at rest under a PD law moves by
///    rounding (1e-12 rad/s and less), a loop converging from 1 rad passes below it only within
///    ~1e-3 rad of its rest point for gains of order 1/s;
///  - dwell 0.5 s: the time |q'| must stay below `speed`. A turning point of a converging loop
///    (q' passing through 0 with |q''| >= lambda_min(K1) |e| / mu_M) stays below `speed` for
///    2 speed / |q''|, which reaches 0.5 s only for K1 / M below 4e-3 / |e| 1/s^2 (0.4 1/s^2 at
///    |e| = tolerance); an overdamped loop creeps at |q'| = lambda_slow |e|, below `speed` at
///    |e| > tolerance only for a slow pole under 0.1 1/s (a 10 s time constant). Both are far
///    from usable gains, so neither is taken for a rest;
///  - tolerance 1e-2 rad: |q - q_d| (Euclidean over joints) beyond which a rest contradicts
///    convergence. The certified loops on the plant rest within 1e-4 rad of q_d (the Bullet
///    plant's semi-implicit integration bias on the 2-link at 1 ms is 6.6e-5 rad), so 1e-2 is
///    two orders above what a true certificate leaves and far below a payload's sag (0.47 rad
///    for 1 kg on the 2-link under computed torque).
struct RestDetectorOptions {
  double speed = 1e-3;      ///< [rad/s] largest |q'_j| counted as rest
  double dwell = 0.5;       ///< [s] time |q'| stays below `speed` before it is a rest
  double tolerance = 1e-2;  ///< [rad] |q - q_d| beyond which a rest is "away from q_d"
};

/// What the RestDetector saw at the newest sample.
struct RestObservation {
  bool at_rest = false;   ///< |q'_j| < speed for every joint since `since` and for >= dwell
  double duration = 0.0;  ///< [s] time at rest so far (0 when moving)
  double error = 0.0;     ///< [rad] |q - q_d| at the newest sample
  bool away = false;      ///< at_rest and error > tolerance
};

/// Tracks how long the arm has been at rest and how far from the set point. Feed each report;
/// reset() when the set point, the law or the robot model changes.
class RestDetector {
 public:
  explicit RestDetector(RestDetectorOptions options = {}) : options_(options) {}
  void reset() { rest_start_.reset(); }
  /// `e` = q - q_d [rad], `qd` = q' [rad/s], at state time `time` [s].
  RestObservation update(double time, const Eigen::VectorXd& qd, const Eigen::VectorXd& e);
  [[nodiscard]] const RestDetectorOptions& options() const { return options_; }

 private:
  RestDetectorOptions options_;
  std::optional<double> rest_start_;
};

/// The plant's flags as far as the certificate cares (the node decodes them from arm_state_t).
struct PlantFlags {
  struct Joint {
    bool voltage_saturated = false, current_saturated = false, torque_saturated = false;
    bool at_hard_stop = false;
  };
  std::vector<Joint> joints;
  bool watchdog_fallback = false;
};

/// Why the plant's flags void any certificate ("certificate withdrawn: joint 1 saturated
/// (torque): the applied torque is not the law's"); nullopt if they do not.
std::optional<std::string> plant_withdrawal(const PlantFlags& flags);

enum class CertificateStatus { kCertified, kNoCertificate, kViolated };

struct CertificateInputs {
  LyapunovReport report;    ///< the law's (certified: its hypotheses hold under the robot model)
  LyapunovVerdict verdict;  ///< the monitor's on this report
  /// The law's envelope of the current segment, if it has one, and the time since it began [s].
  std::optional<CertificateEnvelope> envelope;
  double envelope_time = 0.0;
  double error_norm = 0.0;  ///< |e| as the envelope measures it
  PlantFlags plant;
  /// The law follows the joint reference and it is a set point (not a task objective, not a
  /// moving reference): rule 5 applies.
  bool set_point_law = false;
  RestObservation rest;
  /// The reference is held in steps (hold interpolation, several distinct knots): rule 2.
  bool stepped_reference = false;
};

struct CertificateJudgement {
  CertificateStatus status = CertificateStatus::kNoCertificate;
  std::string reason;    ///< empty when certified
  std::string equation;  ///< the report's equation text, with the envelope's when one applies
};

/// The rules above. Pure: the same inputs, the same judgement.
CertificateJudgement judge_certificate(const CertificateInputs& in);

}  // namespace arm::controller
