#include "lyapunov_reporter.hpp"

#include <cmath>
#include <exception>
#include <limits>
#include <string>

#include "arm_msgs/arm_state_t.hpp"

namespace arm::controller {

namespace {

using arm_msgs::arm_state_t;
using arm_msgs::lyapunov_report_t;

constexpr double kNotReported = std::numeric_limits<double>::quiet_NaN();
constexpr int kLimitFlags =
    int{arm_state_t::JOINT_FLAG_AT_LOWER_LIMIT} | int{arm_state_t::JOINT_FLAG_AT_UPPER_LIMIT};

}  // namespace

PlantFlags plant_flags(int arm_flags, const std::vector<std::int32_t>& joint_flags) {
  PlantFlags p;
  p.joints.resize(joint_flags.size());
  for (std::size_t j = 0; j < joint_flags.size(); ++j) {
    const int f = joint_flags[j];
    p.joints[j] = {(f & arm_state_t::JOINT_FLAG_VOLTAGE_SATURATED) != 0,
                   (f & arm_state_t::JOINT_FLAG_CURRENT_SATURATED) != 0,
                   (f & arm_state_t::JOINT_FLAG_TORQUE_SATURATED) != 0, (f & kLimitFlags) != 0};
  }
  p.watchdog_fallback = (arm_flags & arm_state_t::ARM_FLAG_WATCHDOG_FALLBACK) != 0;
  return p;
}

LyapunovReporter::LyapunovReporter(const LyapunovMonitorOptions& monitor,
                                   const RestDetectorOptions& rest, double disturbance_bound,
                                   double domain_radius)
    : monitor_(monitor),
      rest_(rest),
      disturbance_bound_(disturbance_bound),
      domain_radius_(domain_radius) {}

void LyapunovReporter::restart_segment() {
  monitor_.reset();
  envelope_due_ = true;
}

CertificateStatus LyapunovReporter::report(ControlLaw& law, const JointState& state,
                                           const Reference& reference,
                                           const LyapunovReportInputs& sample,
                                           lyapunov_report_t& m) {
  LyapunovReport v;
  try {
    v = law.lyapunov(state, reference);
  } catch (const std::exception& e) {
    v.certified = false;
    v.reason = std::string("lyapunov() failed: ") + e.what();
  }
  m.law_name = law.name();
  m.citation = v.equation;
  m.v_unit = v.unit;
  m.v = std::isfinite(v.value) ? v.value : kNotReported;
  // V' along the measured motion and the certificate test (LyapunovMonitor: measured slope against
  // the trapezoid mean of the predicted V', with its tolerance and persistence). Not differenced
  // across a swap, a reset, a new plant session or a change of reference.
  if (sample.restart) {
    monitor_.reset();
    rest_.reset();
    envelope_due_ = true;
  }
  const LyapunovVerdict verdict =
      monitor_.update({sample.sim_time, m.v, v.derivative, v.certified, v.half_step_rate});
  m.vdot_measured = verdict.vdot_measured;
  m.vdot_predicted = v.derivative && std::isfinite(*v.derivative) ? *v.derivative : kNotReported;
  m.vdot_tolerance = verdict.checked ? verdict.tolerance : kNotReported;
  const Eigen::VectorXd eq = state.q - reference.q;
  const Eigen::VectorXd eqd =
      reference.qd.size() == state.qd.size() ? Eigen::VectorXd(state.qd - reference.qd) : state.qd;
  m.error_norm = v.error_norm ? *v.error_norm : std::sqrt(eq.squaredNorm() + eqd.squaredNorm());
  // q_d as the law got it; none while a task-encoding law follows an objective (it ignores q_d).
  const bool joint_reference = law.objective_evaluation() == nullptr;
  m.num_joints = joint_reference ? static_cast<std::int32_t>(reference.q.size()) : 0;
  m.q_desired.assign(reference.q.data(), reference.q.data() + m.num_joints);
  if (reference.qd.size() == reference.q.size()) {
    m.qd_desired.assign(reference.qd.data(), reference.qd.data() + m.num_joints);
  } else {
    m.qd_desired.assign(static_cast<std::size_t>(m.num_joints), 0.0);  // empty qd means zero
  }
  // The law's envelope, computed once per segment (from a swap, a new reference, a reset, a new
  // robot model) with |e| at the segment's first report as |e(0)|.
  if (envelope_due_) {
    envelope_due_ = false;
    envelope_start_utime_ = sample.utime;
    EnvelopeRequest request;
    request.e0_norm = m.error_norm;
    request.reference_speed_bound = sample.reference_speed_bound;
    request.disturbance_bound = disturbance_bound_;
    request.domain_radius = domain_radius_;
    envelope_ = law.envelope(request);
  }
  const bool enveloped = envelope_ && envelope_->valid;
  const double since = static_cast<double>(sample.utime - envelope_start_utime_) * 1e-6;
  m.error_bound = enveloped ? envelope_->at(since) : kNotReported;
  m.decay_rate = enveloped ? envelope_->decay_rate : kNotReported;
  m.ultimate_bound = enveloped ? envelope_->ultimate : kNotReported;
  // The judgement (certificate.hpp): the plant's flags, a stepped reference, the monitor, the
  // envelope and a rest away from a set point, in that order.
  CertificateInputs in;
  in.report = v;
  in.verdict = verdict;
  in.envelope = envelope_;
  in.envelope_time = since;
  in.error_norm = m.error_norm;
  in.plant = sample.plant;
  const bool set_point = (reference.qd.size() == 0 || reference.qd.isZero(0.0)) &&
                         (reference.qdd.size() == 0 || reference.qdd.isZero(0.0));
  in.set_point_law = joint_reference && set_point;
  in.rest = rest_.update(state.time, state.qd, eq);
  in.stepped_reference = sample.stepped_reference;
  const CertificateJudgement judged = judge_certificate(in);
  m.citation = judged.equation;
  m.reason = judged.reason;
  switch (judged.status) {
    case CertificateStatus::kCertified:
      m.status = lyapunov_report_t::CERT_CERTIFIED;
      break;
    case CertificateStatus::kViolated:
      m.status = lyapunov_report_t::CERT_VIOLATED;
      break;
    case CertificateStatus::kNoCertificate:
      m.status = lyapunov_report_t::CERT_NO_CERTIFICATE;
      break;
  }
  return judged.status;
}

}  // namespace arm::controller
