// One conformance suite over every registered control law (after OMPL's planner conformance
// tests): construct, defaults valid, refusals that name the parameter, bumpless activation, a
// short closed loop on the plant library, V finite and, when certified, never increasing. The
// checks live in arm_law_conformance (arm/controller/conformance.hpp, where each says what it
// checks and with which tolerance), which arm-law-check runs on a plugin's laws; this suite runs
// them on every built-in law and compares each law's certificate with its entry in a table.
#include "arm/controller/conformance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>

#include "arm/controller/certificate.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"

namespace arm::controller {
namespace {

ConformanceOptions options() { return {{std::filesystem::path(ARM_SHARE_DIR) / "robots"}}; }

std::string failures_of(const CheckResult& r) {
  std::string out;
  for (const auto& f : r.failures) out += "\n  " + f;
  for (const auto& n : r.notes) out += "\n  (" + n + ")";
  return out;
}

class EveryLaw : public ::testing::TestWithParam<std::string> {
 protected:
  void expect_passes(const std::string& check) const {
    const CheckResult r = run_check(default_registry(), GetParam(), check, options());
    EXPECT_EQ(r.check, check);
    EXPECT_TRUE(r.passed) << GetParam() << " fails " << check << ":" << failures_of(r);
  }
};

TEST_P(EveryLaw, ConstructsAndDescribesItself) { expect_passes("describes_itself"); }

TEST_P(EveryLaw, DefaultsAreValidAndARefusedRobotIsNamed) { expect_passes("defaults_valid"); }

TEST_P(EveryLaw, RefusesBadParametersNamingThem) { expect_passes("refuses_bad_parameters"); }

TEST_P(EveryLaw, ActivatesWithoutAJumpOfItsOwn) { expect_passes("bumpless_activation"); }

// Each law's certificate on this standard run, as the node would publish it (judge_certificate
// with the LyapunovMonitor and a RestDetector at their defaults): certified on every report from
// `from` on (before it: no certificate; every law here is certified from the start or never,
// the gradient law too, since it activates with its objective and does not blend), or never
// certified, with a phrase of the reason. A law whose status changes, or a new law
// without an entry, fails here.
struct ExpectedCertificate {
  CertificateStatus status;
  double from;          // [s]
  const char* because;  // a phrase of the reason (no certificate)
};
const std::map<std::string, ExpectedCertificate>& expected_certificates() {
  static const std::map<std::string, ExpectedCertificate> table = {
      {"open_loop_impulse", {CertificateStatus::kNoCertificate, 0.0, "open loop"}},
      {"pd_setpoint", {CertificateStatus::kNoCertificate, 0.0, "gravity"}},
      {"pd_gravity", {CertificateStatus::kCertified, 0.0, ""}},
      {"pole_placement", {CertificateStatus::kCertified, 0.0, ""}},
      {"computed_torque", {CertificateStatus::kCertified, 0.0, ""}},
      {"inverse_dynamics_pd", {CertificateStatus::kNoCertificate, 0.0, "no global certificate"}},
      {"pd_tracking", {CertificateStatus::kCertified, 0.0, ""}},
      {"inertia_square_root", {CertificateStatus::kCertified, 0.0, ""}},
      {"resolved_acceleration", {CertificateStatus::kNoCertificate, 0.0, "not a diffeomorphism"}},
      {"gradient", {CertificateStatus::kCertified, 0.0, ""}},
      {"mrac_1dof", {CertificateStatus::kCertified, 0.0, ""}},
      {"adaptive_gravity_pd", {CertificateStatus::kNoCertificate, 0.0, "manifold"}},
      {"adaptive_computed_torque",
       {CertificateStatus::kNoCertificate, 0.0, "no convergence proof"}},
      {"craig_hsu_sastry", {CertificateStatus::kCertified, 0.0, ""}},
      {"slotine_li", {CertificateStatus::kCertified, 0.0, ""}},
      {"tomei_adaptive_pd", {CertificateStatus::kCertified, 0.0, ""}},
  };
  return table;
}

// The closed_loop check (conformance_closed_loop.cpp: the run, the judgement and the
// tolerances), and the law's certificate on it as its table entry says.
TEST_P(EveryLaw, ClosedLoopSettlesWithItsExpectedCertificate) {
  const auto expected_it = expected_certificates().find(GetParam());
  ASSERT_NE(expected_it, expected_certificates().end())
      << GetParam() << " has no entry in expected_certificates()";
  const ExpectedCertificate& expected = expected_it->second;
  CertificateOutcome seen;
  const CheckResult r = run_check(default_registry(), GetParam(), "closed_loop", options(), &seen);
  EXPECT_TRUE(r.passed) << GetParam() << " fails closed_loop:" << failures_of(r);
  for (const auto& n : r.notes) std::cout << GetParam() << ": " << n << "\n";
  RecordProperty("robot", seen.robot);
  if (expected.status == CertificateStatus::kCertified) {
    ASSERT_TRUE(seen.certified_from.has_value())
        << GetParam() << " never certified: " << (seen.reasons.empty() ? "" : seen.reasons.back());
    EXPECT_NEAR(*seen.certified_from, expected.from, 1e-9) << GetParam();
  } else {
    EXPECT_FALSE(seen.certified_from.has_value())
        << GetParam() << " certified from t = " << seen.certified_from.value_or(0.0) << " s";
    ASSERT_FALSE(seen.reasons.empty());
    for (const auto& reason : seen.reasons) {
      EXPECT_NE(reason.find(expected.because), std::string::npos) << GetParam() << ": " << reason;
    }
  }
}

struct LawName {
  std::string operator()(const ::testing::TestParamInfo<std::string>& p) const { return p.param; }
};
INSTANTIATE_TEST_SUITE_P(Registry, EveryLaw, ::testing::ValuesIn(default_registry().names()),
                         LawName());

TEST(Registry, UnknownLawIsRefusedNamingTheKnownOnes) {
  try {
    (void)default_registry().create("r2d2");
    FAIL();
  } catch (const ControlError& e) {
    EXPECT_NE(std::string(e.what()).find("pd_gravity"), std::string::npos) << e.what();
  }
  EXPECT_GE(default_registry().names().size(), 7U);
}

// The checks can fail. A joint PD without gravity cancellation that claims Theorem 3's
// certificate on the 2-link arm under gravity (V = 1/2 e^T Kp e + 1/2 q'^T M q', V' = -q'^T Kd q'
// only when k = 0): its arm rests where the spring balances gravity, far from the set point, and
// the node's judgement says CERT_VIOLATED; and a law that calls itself by another name than its
// registered one fails describes_itself.
class LyingPd final : public ControlLaw {
 public:
  explicit LyingPd(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  std::string description() const override {
    return "PD that ignores gravity but claims a certificate";
  }
  std::string equation() const override { return "eq. 3 (claims Theorem 3)"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "N m/rad", ParameterShape::kScalar, 0.0, 1e6, true, 10.0, "stiffness"},
            {"kd", "N m s/rad", ParameterShape::kScalar, 0.0, 1e5, true, 1.0, "damping"}};
  }

 protected:
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    return -parameters().scalar("kp") * (s.q - r.q) - parameters().scalar("kd") * s.qd;
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const Eigen::VectorXd e = s.q - r.q;
    LyapunovReport out;
    out.equation = "Theorem 3 (wrongly claimed)";
    out.value = 0.5 * parameters().scalar("kp") * e.squaredNorm() +
                0.5 * s.qd.dot(model::mass_matrix(context().model, data(), s.q) * s.qd);
    out.derivative = -parameters().scalar("kd") * s.qd.squaredNorm();
    out.certified = true;
    return out;
  }

 private:
  std::string name_;
};

TEST(ConformanceChecks, CatchALawWhoseClaimedCertificateTheMotionContradicts) {
  Registry registry;
  registry.add("lying_pd", [] { return std::make_unique<LyingPd>("lying_pd"); });
  const CheckResult r = run_check(registry, "lying_pd", "closed_loop", options());
  EXPECT_FALSE(r.passed);
  EXPECT_TRUE(std::any_of(r.failures.begin(), r.failures.end(), [](const std::string& f) {
    return f.find("CERT_VIOLATED") != std::string::npos;
  })) << failures_of(r);
  // Everything else about it conforms.
  EXPECT_TRUE(run_check(registry, "lying_pd", "refuses_bad_parameters", options()).passed);
}

TEST(ConformanceChecks, CatchALawNamedOtherwiseThanRegistered) {
  Registry registry;
  registry.add("registered_name", [] { return std::make_unique<LyingPd>("another_name"); });
  const CheckResult r = run_check(registry, "registered_name", "describes_itself", options());
  EXPECT_FALSE(r.passed);
  ASSERT_EQ(r.failures.size(), 1U) << failures_of(r);
  EXPECT_NE(r.failures[0].find("'another_name'"), std::string::npos) << r.failures[0];
}

}  // namespace
}  // namespace arm::controller
