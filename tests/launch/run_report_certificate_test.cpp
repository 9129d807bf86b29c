// The report's certificate summary and its expect.certificate checks, on a log made in-process
// (tests/armlog/log_maker: planar_2link under computed_torque with a controller model at half
// the plant's inertial parameters, so LYAPUNOV reports CERT_VIOLATED by the V' test within the
// first second). The counts are compared with the controller's own and with the reports decoded
// here independently of run_report.cpp; every comparison is exact (counts, and sim times that
// are whole steps of the lockstep log).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm/messages/decode.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "log_maker.hpp"
#include "run_report.hpp"
#include "temp_path.hpp"

namespace arm::launch {
namespace {

namespace fs = std::filesystem;
using arm_msgs::lyapunov_report_t;

constexpr double kDuration = 1.0;  // [s] sim time of the recorded run
constexpr double kDt = 1e-3;       // [s] its step

struct Recorded {
  armlog::test::ViolationRun run;
  std::vector<lyapunov_report_t> reports;  // decoded here, in log order
};

const Recorded& recorded() {
  static const Recorded r = [] {
    Recorded out;
    const fs::path dir = arm::test::unique_temp_path("arm_run_report_certificate_test");
    out.run = armlog::test::record_violation_run(dir.string(), armlog::test::Violating::kWrongModel,
                                                 kDuration);
    lcm::LogFile file(out.run.log, "r");
    while (const lcm::LogEvent* ev = file.readNextEvent()) {
      if (ev->channel != std::string(armlog::test::kPrefix) + "/LYAPUNOV") continue;
      const auto m = messages::decode<lyapunov_report_t>(ev->data, ev->datalen);
      if (m) out.reports.push_back(*m);
    }
    return out;
  }();
  return r;
}

// The run's scenario with the given expect: section (planar_2link, prefix arm1, lockstep).
Scenario scenario(const std::string& expect) {
  const fs::path file = arm::test::unique_temp_path("arm_run_report_certificate", ".yaml");
  {
    std::ofstream out(file);
    out << "robot: planar_2link\nprefix: " << armlog::test::kPrefix
        << "\nclock: lockstep\nduration: " << kDuration << "\nexpect:\n"
        << expect;
  }
  Scenario s = load_scenario(file.string());
  fs::remove(file);
  return s;
}

const CheckResult& check_named(const std::vector<CheckResult>& all, const std::string& prefix) {
  for (const auto& c : all) {
    if (c.name.rfind(prefix, 0) == 0) return c;
  }
  static const CheckResult none{"(missing)", false, ""};
  ADD_FAILURE() << "no check named '" << prefix << "...'";
  return none;
}

TEST(RunReportCertificate, SummaryCountsEveryReportByStatusAndFindsTheFirstAndLongestViolation) {
  const Recorded& rec = recorded();
  ASSERT_GT(rec.run.violations, 0) << "the wrong-model run must violate its certificate";
  const Scenario s = scenario("  certificate: {violations_max: 0}\n");
  const RunReport r = read_run(s, rec.run.log);
  const auto summary = certificate_summary(r);
  ASSERT_EQ(summary.size(), 1U);
  const CertificateSummary& c = summary[0];
  EXPECT_EQ(c.law, "computed_torque");
  EXPECT_EQ(c.certified + c.no_certificate + c.violated, rec.run.reports);
  EXPECT_EQ(c.violated, rec.run.violations);

  // Independently: the counts, the first violation and the longest run of consecutive
  // CERT_VIOLATED reports, from the decoded reports (state k is at k steps in lockstep).
  std::int64_t certified = 0, none = 0, violated = 0, run = 0, best = 0;
  std::int64_t best_from = -1, best_to = -1, run_from = -1, first_seq = -1;
  std::string first_reason;
  for (const auto& m : rec.reports) {
    if (m.status == lyapunov_report_t::CERT_VIOLATED) {
      ++violated;
      if (first_seq < 0) {
        first_seq = m.state_seq;
        first_reason = m.reason;
      }
      if (run++ == 0) run_from = m.state_seq;
      if (run > best) {
        best = run;
        best_from = run_from;
        best_to = m.state_seq;
      }
    } else {
      run = 0;
      (m.status == lyapunov_report_t::CERT_CERTIFIED ? certified : none) += 1;
    }
  }
  EXPECT_EQ(c.certified, certified);
  EXPECT_EQ(c.no_certificate, none);
  EXPECT_EQ(c.violated, violated);
  EXPECT_NEAR(c.first_violation_t, static_cast<double>(first_seq) * kDt, 1e-9);  // [s] rounding
  EXPECT_EQ(c.first_violation_reason, first_reason);
  EXPECT_FALSE(c.first_violation_reason.empty());
  EXPECT_EQ(c.longest_reports, best);
  EXPECT_NEAR(c.longest_from, static_cast<double>(best_from) * kDt, 1e-9);
  EXPECT_NEAR(c.longest_to, static_cast<double>(best_to) * kDt, 1e-9);

  const std::string text = format_summary(s, r);
  EXPECT_NE(text.find(fmt::format("certificate of computed_torque: {} certified, {} no "
                                  "certificate, {} violated",
                                  certified, none, violated)),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("first violation at t = "), std::string::npos) << text;
  EXPECT_NE(text.find(first_reason), std::string::npos) << text;
  EXPECT_NE(text.find(fmt::format("({} reports)", best)), std::string::npos) << text;
}

TEST(RunReportCertificate, ViolationsMaxFailsAboveTheCountAndPassesAtIt) {
  const Recorded& rec = recorded();
  const RunReport r = read_run(scenario("  certificate: {violations_max: 0}\n"), rec.run.log);
  {
    const auto checks = check_expectations(scenario("  certificate: {violations_max: 0}\n"), r);
    const CheckResult& c = check_named(checks, "certificate: violations_max 0");
    EXPECT_FALSE(c.pass) << c.detail;
    EXPECT_NE(c.detail.find(fmt::format("{} violations", rec.run.violations)), std::string::npos)
        << c.detail;
  }
  {
    const auto checks = check_expectations(
        scenario(fmt::format("  certificate: {{violations_max: {}}}\n", rec.run.violations)), r);
    const CheckResult& c = check_named(checks, "certificate: violations_max");
    EXPECT_TRUE(c.pass) << c.detail;
  }
  {
    const auto checks = check_expectations(
        scenario(fmt::format("  certificate: {{violations_max: {}}}\n", rec.run.violations - 1)),
        r);
    EXPECT_FALSE(check_named(checks, "certificate: violations_max").pass);
  }
}

TEST(RunReportCertificate, ExpectViolationNeedsTheFirstViolationInItsWindow) {
  const Recorded& rec = recorded();
  const RunReport r = read_run(scenario("  certificate: {violations_max: 0}\n"), rec.run.log);
  const double first = certificate_summary(r).at(0).first_violation_t;
  ASSERT_GT(first, 0.0);
  ASSERT_LT(first, kDuration);
  auto pass = [&](const std::string& rule) {
    const auto checks = check_expectations(scenario("  certificate: " + rule + "\n"), r);
    const CheckResult& c = check_named(checks, "certificate");
    return c.pass;
  };
  EXPECT_TRUE(pass("{expect_violation: {after: 0}}"));
  EXPECT_TRUE(pass(fmt::format("{{expect_violation: {{after: {}, before: {}}}}}", first, first)));
  EXPECT_FALSE(pass(fmt::format("{{expect_violation: {{after: {}}}}}", first + 0.002)))
      << "the first violation is before 'after'";
  EXPECT_FALSE(pass(fmt::format("{{expect_violation: {{after: 0, before: {}}}}}", first - 0.002)))
      << "the first violation is after 'before'";
}

TEST(RunReportCertificate, PerLawRulesApplyToTheirLawAndTheRestToEveryOther) {
  const Recorded& rec = recorded();
  const RunReport r = read_run(scenario("  certificate: {violations_max: 0}\n"), rec.run.log);
  const auto checks =
      check_expectations(scenario("  certificate:\n    violations_max: 0\n"
                                  "    computed_torque: {expect_violation: {after: 0}}\n"),
                         r);
  const CheckResult& own = check_named(checks, "certificate of computed_torque");
  EXPECT_TRUE(own.pass) << own.detail;
  const CheckResult& rest = check_named(checks, "certificate: violations_max 0 (every other law)");
  EXPECT_TRUE(rest.pass) << rest.detail;
  EXPECT_EQ(rest.detail, "no other law reported");

  const auto absent =
      check_expectations(scenario("  certificate: {pd_gravity: {violations_max: 0}}\n"), r);
  const CheckResult& c = check_named(absent, "certificate of pd_gravity");
  EXPECT_FALSE(c.pass) << "a law named in the rule that never reported";
  EXPECT_NE(c.detail.find("no LYAPUNOV report of pd_gravity"), std::string::npos) << c.detail;
}

}  // namespace
}  // namespace arm::launch
