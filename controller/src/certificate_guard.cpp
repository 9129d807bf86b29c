#include "arm/controller/certificate_guard.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <utility>

#include "arm/controller/registry.hpp"

namespace arm::controller {

namespace {

// "what: text", or the text alone when `what` is empty (the caller names the place itself).
template <typename... Args>
std::string said(const std::string& what, fmt::format_string<Args...> f, Args&&... args) {
  const std::string text = fmt::format(f, std::forward<Args>(args)...);
  return what.empty() ? text : what + ": " + text;
}

std::optional<std::string> counts_problem(const CertificateGuardOptions& o,
                                          const std::string& what) {
  if (o.violations < 1) {
    return said(what, "violations must be >= 1 (consecutive CERT_VIOLATED reports), got {}",
                o.violations);
  }
  if (!(o.max_torque_jump > 0.0)) {
    return said(what, "max_torque_jump must be > 0 N m (or unbounded), got {}", o.max_torque_jump);
  }
  return std::nullopt;
}

// The law's command at `state` for set point `q_d` (a fresh, configured instance each time, so
// that a law with memory starts from the same state).
Eigen::VectorXd command_for(const CertificateGuardOptions& o, const Registry& registry,
                            const ControlContext& context, const JointState& state,
                            const Eigen::VectorXd& q_d) {
  auto law = registry.create(o.law);
  const ConfigureResult c = law->configure(context, o.gains);
  if (!c.ok) throw ControlError(c.reason);
  Reference ref;
  ref.q = q_d;
  law->activate(state, ref);
  return law->compute(state, ref);
}

}  // namespace

std::optional<std::string> certificate_guard_problem(const CertificateGuardOptions& o,
                                                     const ControlContext& context,
                                                     const std::string& what,
                                                     const Registry& registry) {
  if (auto bad = counts_problem(o, what)) return bad;
  if (!registry.contains(o.law)) {
    std::string known;
    for (const auto& name : registry.names()) known += (known.empty() ? "" : ", ") + name;
    return said(what, "unknown guard law '{}'; known laws: {}", o.law, known);
  }
  const ConfigureResult c = registry.create(o.law)->configure(context, o.gains);
  if (!c.ok) return said(what, "guard law '{}' refuses its gains: {}", o.law, c.reason);
  // It must hold the set point it is given: its command at rest must depend on q_d.
  const int n = context.model.dof();
  JointState rest;
  rest.q = Eigen::VectorXd::Zero(n);
  rest.qd = Eigen::VectorXd::Zero(n);
  try {
    const Eigen::VectorXd here = command_for(o, registry, context, rest, rest.q);
    const Eigen::VectorXd there =
        command_for(o, registry, context, rest, Eigen::VectorXd::Constant(n, 0.1));  // [rad] away
    if (!((here - there).cwiseAbs().maxCoeff() > 0.0)) {
      return said(
          what,
          "guard law '{}' does not follow a joint set point (its command ignores q_d), so it "
          "cannot hold the arm; use a set-point law such as pd_gravity",
          o.law);
    }
  } catch (const std::exception& e) {
    return said(what, "guard law '{}' cannot hold a joint set point: {}", o.law, e.what());
  }
  return std::nullopt;
}

CertificateGuard::CertificateGuard(CertificateGuardOptions options) : options_(std::move(options)) {
  if (auto bad = counts_problem(options_, "guard")) throw std::invalid_argument(*bad);
}

std::optional<GuardTrip> CertificateGuard::update(const GuardSample& s) {
  if (trip_) return std::nullopt;
  if (options_.envelope && std::isfinite(s.error_norm) && std::isfinite(s.error_bound) &&
      s.error_norm > s.error_bound) {
    trip_ = GuardTrip{TripCause::kEnvelope, s.time, s.law,
                      fmt::format("law {} left its envelope at t = {:.4f} s: |e| = {:.4g} > bound "
                                  "{:.4g}",
                                  s.law, s.time, s.error_norm, s.error_bound)};
    return trip_;
  }
  switch (s.status) {
    case CertificateStatus::kViolated:
      ++run_;
      break;
    case CertificateStatus::kCertified:
      run_ = 0;
      break;
    case CertificateStatus::kNoCertificate:
      break;
  }
  if (run_ >= options_.violations) {
    trip_ = GuardTrip{TripCause::kViolations, s.time, s.law,
                      fmt::format("law {} CERT_VIOLATED in {} consecutive reports, the last at t = "
                                  "{:.4f} s: {}",
                                  s.law, run_, s.time, s.reason)};
    return trip_;
  }
  return std::nullopt;
}

}  // namespace arm::controller
