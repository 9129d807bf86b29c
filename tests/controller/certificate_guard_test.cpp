// The certificate guard's decision, without a bus (controller/include/arm/controller/
// certificate_guard.hpp): a run of CERT_VIOLATED reports trips it, a certified report ends the
// run, a report without a certificate neither counts nor ends it, an error outside the envelope
// trips at once, a tripped guard never asks again (no swap back), and bad options are refused
// with a text that names what is wrong. Exact comparisons: the guard counts and compares, it
// computes nothing that rounds.
#include "arm/controller/certificate_guard.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "arm/model/loaders.hpp"

namespace arm::controller {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

GuardSample report(CertificateStatus status, double t, double error = kNaN, double bound = kNaN) {
  GuardSample s;
  s.time = t;
  s.law = "computed_torque";
  s.status = status;
  s.reason = status == CertificateStatus::kViolated ? "V' measured above predicted" : "";
  s.error_norm = error;
  s.error_bound = bound;
  return s;
}

CertificateGuardOptions options(int violations) {
  CertificateGuardOptions o;
  o.violations = violations;
  return o;
}

ControlContext two_link() {
  const model::RobotDescription robot =
      model::load_robot("planar_2link", model::robot_search_path(""));
  ControlContext c;
  c.model = robot.model;
  c.robot_model = robot.model;
  return c;
}

TEST(CertificateGuard, TripsAtTheNthConsecutiveViolationNotBefore) {
  CertificateGuard guard(options(5));
  for (int k = 0; k < 4; ++k) {
    EXPECT_FALSE(guard.update(report(CertificateStatus::kViolated, 0.001 * k))) << "report " << k;
  }
  EXPECT_EQ(guard.run(), 4);
  const auto trip = guard.update(report(CertificateStatus::kViolated, 0.004));
  ASSERT_TRUE(trip.has_value());
  EXPECT_EQ(trip->cause, TripCause::kViolations);
  EXPECT_EQ(trip->time, 0.004);
  EXPECT_EQ(trip->law, "computed_torque");
  EXPECT_NE(trip->text.find("5 consecutive"), std::string::npos) << trip->text;
  EXPECT_NE(trip->text.find("V' measured above predicted"), std::string::npos) << trip->text;
  EXPECT_TRUE(guard.tripped());
}

TEST(CertificateGuard, ACertifiedReportEndsTheRun) {
  CertificateGuard guard(options(3));
  // violated, violated, certified, violated, violated: never three in a row
  for (const CertificateStatus s :
       {CertificateStatus::kViolated, CertificateStatus::kViolated, CertificateStatus::kCertified,
        CertificateStatus::kViolated, CertificateStatus::kViolated}) {
    EXPECT_FALSE(guard.update(report(s, 0.0)));
  }
  EXPECT_EQ(guard.run(), 2);
  EXPECT_TRUE(guard.update(report(CertificateStatus::kViolated, 0.0)).has_value());
}

TEST(CertificateGuard, AReportWithoutACertificateNeitherCountsNorEndsTheRun) {
  CertificateGuard guard(options(3));
  EXPECT_FALSE(guard.update(report(CertificateStatus::kViolated, 0.0)));
  for (int k = 0; k < 100; ++k)
    EXPECT_FALSE(guard.update(report(CertificateStatus::kNoCertificate, 0.0)));
  EXPECT_EQ(guard.run(), 1);
  EXPECT_FALSE(guard.update(report(CertificateStatus::kViolated, 0.0)));
  EXPECT_TRUE(guard.update(report(CertificateStatus::kViolated, 0.0)).has_value());
}

TEST(CertificateGuard, RestartEndsTheRunOfTheLawBefore) {
  CertificateGuard guard(options(3));
  guard.update(report(CertificateStatus::kViolated, 0.0));
  guard.update(report(CertificateStatus::kViolated, 0.0));
  guard.restart();  // another law was swapped in
  EXPECT_EQ(guard.run(), 0);
  EXPECT_FALSE(guard.update(report(CertificateStatus::kViolated, 0.0)));
}

TEST(CertificateGuard, AnErrorOutsideTheEnvelopeTripsAtOnceWhateverTheStatus) {
  CertificateGuard guard(options(1000));
  EXPECT_FALSE(guard.update(report(CertificateStatus::kCertified, 0.1, 0.5, 0.5)));   // on it
  EXPECT_FALSE(guard.update(report(CertificateStatus::kCertified, 0.2, 0.4, kNaN)));  // no bound
  const auto trip = guard.update(report(CertificateStatus::kNoCertificate, 0.3, 0.51, 0.5));
  ASSERT_TRUE(trip.has_value());
  EXPECT_EQ(trip->cause, TripCause::kEnvelope);
  EXPECT_NE(trip->text.find("left its envelope"), std::string::npos) << trip->text;
  EXPECT_NE(trip->text.find("0.51"), std::string::npos) << trip->text;
}

TEST(CertificateGuard, WithTheEnvelopeRuleOffAnEnvelopeExitAloneDoesNotTrip) {
  CertificateGuardOptions o = options(2);
  o.envelope = false;
  CertificateGuard guard(o);
  EXPECT_FALSE(guard.update(report(CertificateStatus::kCertified, 0.1, 10.0, 0.5)));
  EXPECT_FALSE(guard.tripped());
}

TEST(CertificateGuard, OnceTrippedItStaysTrippedAndNeverAsksAgain) {
  CertificateGuard guard(options(1));
  const auto first = guard.update(report(CertificateStatus::kViolated, 1.0));
  ASSERT_TRUE(first.has_value());
  // Whatever follows (the guard law certified, violated, outside its envelope, a restart), the
  // guard reports nothing more and keeps the first trip: it never asks to swap back.
  guard.restart();
  for (int k = 0; k < 50; ++k) {
    EXPECT_FALSE(guard.update(report(CertificateStatus::kCertified, 1.1)));
    EXPECT_FALSE(guard.update(report(CertificateStatus::kViolated, 1.2, 9.0, 1.0)));
  }
  ASSERT_TRUE(guard.tripped());
  EXPECT_EQ(guard.trip()->time, 1.0);
  EXPECT_EQ(guard.trip()->text, first->text);
}

TEST(CertificateGuard, BadCountsAndBoundsAreRefusedNamingTheOption) {
  EXPECT_THROW(CertificateGuard(options(0)), std::invalid_argument);
  const ControlContext c = two_link();
  auto text = certificate_guard_problem(options(0), c, "--guard");
  ASSERT_TRUE(text.has_value());
  EXPECT_NE(text->find("--guard: violations must be >= 1"), std::string::npos) << *text;
  CertificateGuardOptions jump;
  jump.max_torque_jump = 0.0;
  text = certificate_guard_problem(jump, c, "--guard");
  ASSERT_TRUE(text.has_value());
  EXPECT_NE(text->find("max_torque_jump must be > 0"), std::string::npos) << *text;
  jump.max_torque_jump = kNaN;
  EXPECT_TRUE(certificate_guard_problem(jump, c).has_value());
}

TEST(CertificateGuard, AnUnknownLawOrBadGainsAreRefusedNamingThem) {
  const ControlContext c = two_link();
  CertificateGuardOptions o;
  o.law = "pd_gravty";
  auto text = certificate_guard_problem(o, c, "controller.guard");
  ASSERT_TRUE(text.has_value());
  EXPECT_NE(text->find("controller.guard: unknown guard law 'pd_gravty'; known laws:"),
            std::string::npos)
      << *text;
  EXPECT_NE(text->find("pd_gravity"), std::string::npos) << *text;
  o.law = "pd_gravity";
  o.gains = {{"kp", {-1.0}}};
  text = certificate_guard_problem(o, c, "--guard");
  ASSERT_TRUE(text.has_value());
  EXPECT_NE(text->find("guard law 'pd_gravity' refuses its gains"), std::string::npos) << *text;
  EXPECT_NE(text->find("kp"), std::string::npos) << *text;
  o.gains = {{"kq", {1.0}}};
  EXPECT_TRUE(certificate_guard_problem(o, c).has_value());
}

TEST(CertificateGuard, ALawThatIgnoresTheJointSetPointCannotBeTheGuard) {
  const ControlContext c = two_link();
  CertificateGuardOptions o;
  o.law = "gradient";  // a task-encoding law (sec. 4): follows an objective, not q_d
  const auto text = certificate_guard_problem(o, c, "--guard");
  ASSERT_TRUE(text.has_value());
  EXPECT_NE(text->find("guard law 'gradient'"), std::string::npos) << *text;
  EXPECT_NE(text->find("set point"), std::string::npos) << *text;
}

TEST(CertificateGuard, TheDefaultsAndSetPointLawsAreAccepted) {
  const ControlContext c = two_link();
  EXPECT_FALSE(certificate_guard_problem(CertificateGuardOptions{}, c)) << "pd_gravity defaults";
  CertificateGuardOptions o;
  o.gains = {{"kp", {30.0, 0.6}}, {"kd", {6.0, 0.12}}};
  EXPECT_FALSE(certificate_guard_problem(o, c));
  o = {};
  o.law = "computed_torque";
  EXPECT_FALSE(certificate_guard_problem(o, c));
}

}  // namespace
}  // namespace arm::controller
