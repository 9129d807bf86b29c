#include "arm/controller/certificate.hpp"

#include <fmt/format.h>

namespace arm::controller {

RestObservation RestDetector::update(double time, const Eigen::VectorXd& qd,
                                     const Eigen::VectorXd& e) {
  RestObservation out;
  out.error = e.norm();
  const bool slow = qd.size() == 0 || qd.cwiseAbs().maxCoeff() < options_.speed;
  if (!slow) {
    rest_start_.reset();
    return out;
  }
  if (!rest_start_) rest_start_ = time;
  out.duration = time - *rest_start_;
  out.at_rest = out.duration >= options_.dwell - 1e-9;
  out.away = out.at_rest && out.error > options_.tolerance;
  return out;
}

std::optional<std::string> plant_withdrawal(const PlantFlags& flags) {
  for (std::size_t j = 0; j < flags.joints.size(); ++j) {
    const PlantFlags::Joint& f = flags.joints[j];
    if (f.voltage_saturated || f.current_saturated || f.torque_saturated) {
      return fmt::format(
          "certificate withdrawn: joint {} saturated ({}{}{}): the applied torque is not the law's",
          j, f.voltage_saturated ? "voltage " : "", f.current_saturated ? "current " : "",
          f.torque_saturated ? "torque" : "");
    }
    if (f.at_hard_stop) {
      return fmt::format("certificate withdrawn: joint {} is at a hard stop (outside force)", j);
    }
  }
  if (flags.watchdog_fallback) {
    return "certificate withdrawn: the plant applied its watchdog fallback, not the law";
  }
  return std::nullopt;
}

CertificateJudgement judge_certificate(const CertificateInputs& in) {
  CertificateJudgement out;
  const bool enveloped = in.envelope && in.envelope->valid;
  out.equation = in.report.equation;
  if (enveloped) out.equation += "; envelope: " + in.envelope->equation;
  const auto no = [&](std::string reason) {
    out.status = CertificateStatus::kNoCertificate;
    out.reason = std::move(reason);
    return out;
  };
  const auto violated = [&](std::string reason) {
    out.status = CertificateStatus::kViolated;
    out.reason = std::move(reason);
    return out;
  };
  if (auto w = plant_withdrawal(in.plant)) return no(*w);
  if (in.stepped_reference) {
    return no(
        "the reference is held in steps (hold interpolation): it is not continuously "
        "differentiable, so Theorem 4 does not apply, and a set-point certificate would restart "
        "at every step");
  }
  if (in.report.certified && in.verdict.violated) return violated(in.verdict.reason);
  if (enveloped) {
    const double bound = in.envelope->at(in.envelope_time);
    if (in.error_norm > bound) {
      return violated(
          fmt::format("|e| = {:.4g} is outside the envelope {:.4g} ({}), {:.4g} s into it",
                      in.error_norm, bound, in.envelope->equation, in.envelope_time));
    }
  }
  if (in.report.certified && in.set_point_law && in.rest.away) {
    return violated(fmt::format(
        "the arm is at rest away from its set point: |q - q_d| = {:.4g} rad after {:.3g} s with "
        "|q'| below the rest speed; the certificate ({}) says the only rest is q_d",
        in.rest.error, in.rest.duration, in.report.equation));
  }
  if (in.report.certified || enveloped) {
    out.status = CertificateStatus::kCertified;
    out.reason.clear();
    return out;
  }
  return no(in.report.reason.empty() ? "the law gives no certificate here" : in.report.reason);
}

}  // namespace arm::controller
