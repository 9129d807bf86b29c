// A log whose LYAPUNOV reports are lyapunov_report_t version 1 (the field citation had another
// name: the same bytes under another fingerprint) reads like the same log written with
// the current version: armlog info and csv print the same, and the run report (arm-scenario
// report) finds the same reports, summary and expect: results. The version-1 payloads are built
// here from the raw bytes: the old fingerprint, then the current encoding's body. Exact: the two
// logs differ only in those fingerprints, so every output must be identical (but the path).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "commands.hpp"
#include "run_report.hpp"
#include "temp_path.hpp"

namespace arm::launch {
namespace {

namespace fs = std::filesystem;
using arm_msgs::arm_state_t;
using arm_msgs::lyapunov_report_t;

constexpr int kStates = 20;  // 1 ms apart
// Version 1's fingerprint as its messages start with it, written out here rather than taken from
// legacy_fingerprints.hpp (messages_legacy_fingerprint_test derives it from the old .lcm file).
constexpr std::uint64_t kVersion1 = 0xc410b9cecb71a3a3ULL;

template <typename T>
std::vector<std::uint8_t> encode(const T& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  return b;
}

void put(lcm::LogFile& log, int k, const std::string& channel, std::vector<std::uint8_t> bytes) {
  lcm::LogEvent ev{};
  ev.eventnum = k;
  ev.timestamp = 1000 + k;
  ev.channel = channel;
  ev.datalen = static_cast<std::int32_t>(bytes.size());
  ev.data = bytes.data();
  ASSERT_EQ(log.writeEvent(&ev), 0);
}

// States 0..19 of a 2-link arm coming to rest, each answered by a certified report whose V falls.
std::string write_log(bool version1) {
  const std::string path =
      arm::test::unique_temp_path(version1 ? "arm_lyapunov_v1_log" : "arm_lyapunov_v2_log", ".lcm")
          .string();
  lcm::LogFile log(path, "w");
  EXPECT_TRUE(log.good());
  int event = 0;
  for (int k = 0; k < kStates; ++k) {
    arm_state_t s{};
    s.utime = k * 1000;
    s.sender_id = 77;
    s.seq = k;
    s.sim_utime = k * 1000;
    s.step_count = k;
    s.arm_flags = arm_state_t::ARM_FLAG_LOCKSTEP;
    s.num_joints = 2;
    s.joint_names = {"joint1", "joint2"};
    for (auto* v : {&s.q, &s.qd, &s.motor_q, &s.motor_qd, &s.tau_measured, &s.tau_applied,
                    &s.voltage_applied, &s.motor_current}) {
      v->assign(2, 0.0);
    }
    s.q = {0.3 - 0.01 * k, -0.2 + 0.01 * k};
    s.joint_flags.assign(2, 0);
    put(log, event++, "planar_2link/ARM_STATE", encode(s));

    lyapunov_report_t l{};
    l.utime = s.utime;
    l.sender_id = 88;
    l.seq = k;
    l.law_name = "pd_gravity";
    l.citation = "Theorem 3, eq. 20";
    l.state_seq = k;
    l.v_unit = std::string(1, 'J');  // (GCC 12's -Wrestrict misfires on = "J" at -O3)
    l.v = 2.0 - 0.05 * k;
    l.vdot_measured = -50.0;
    l.vdot_predicted = -50.0;
    l.vdot_tolerance = 0.1;
    l.error_norm = 0.4 - 0.01 * k;
    l.error_bound = 1.0;
    l.decay_rate = 2.0;
    l.ultimate_bound = 0.0;
    l.num_joints = 2;
    l.q_desired = {0.1, 0.0};
    l.qd_desired = {0.0, 0.0};
    l.status = lyapunov_report_t::CERT_CERTIFIED;
    auto bytes = encode(l);
    if (version1) {  // the old fingerprint, big-endian, before the unchanged body
      for (int i = 0; i < 8; ++i)
        bytes[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(kVersion1 >> (56 - 8 * i));
    }
    put(log, event++, "planar_2link/LYAPUNOV", std::move(bytes));
  }
  return path;
}

struct Logs {
  std::string current = write_log(false);
  std::string version1 = write_log(true);
  Logs() = default;
  Logs(const Logs&) = delete;
  Logs& operator=(const Logs&) = delete;
  ~Logs() {
    fs::remove(current);
    fs::remove(version1);
  }
};

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos;
       at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

TEST(LyapunovVersion1Log, ArmlogInfoAndCsvPrintWhatTheyPrintForTheCurrentVersion) {
  const Logs logs;
  for (const bool json : {false, true}) {
    std::ostringstream out_new, err_new, out_old, err_old;
    EXPECT_EQ(armlog::run_info({logs.current, json, false}, out_new, err_new), 0) << err_new.str();
    EXPECT_EQ(armlog::run_info({logs.version1, json, false}, out_old, err_old), 0) << err_old.str();
    EXPECT_EQ(replaced(out_old.str(), logs.version1, "LOG"),
              replaced(out_new.str(), logs.current, "LOG"));
    EXPECT_EQ(err_old.str(), err_new.str());
    EXPECT_NE(out_new.str().find("lyapunov_report_t"), std::string::npos) << out_new.str();
  }
  std::ostringstream csv_new, err_new, csv_old, err_old;
  EXPECT_EQ(
      armlog::run_csv({logs.current, "planar_2link/LYAPUNOV", {}, "", false}, csv_new, err_new), 0)
      << err_new.str();
  EXPECT_EQ(
      armlog::run_csv({logs.version1, "planar_2link/LYAPUNOV", {}, "", false}, csv_old, err_old), 0)
      << err_old.str();
  EXPECT_EQ(csv_old.str(), csv_new.str());
  const std::string csv = csv_new.str();
  EXPECT_NE(csv.find("citation"), std::string::npos) << csv.substr(0, 400);
  EXPECT_NE(csv.find("Theorem 3, eq. 20"), std::string::npos) << csv.substr(0, 400);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), kStates + 1) << "header and one row each";
}

TEST(LyapunovVersion1Log, RunReportReadsEveryReportAsForTheCurrentVersion) {
  const Logs logs;
  const fs::path file = arm::test::unique_temp_path("arm_lyapunov_v1_log", ".yaml");
  {
    std::ofstream out(file);
    out << "robot: planar_2link\nclock: lockstep\nduration: 0.019\ninitial_q: [0.3, -0.2]\n"
           "cites: \"Koditschek (1987), sec. 4.2.1, Theorem 3, eq. 20\"\n"
           "expect:\n  lyapunov_non_increasing: {from: 0.0, tolerance: 1.0e-9}\n"
           "  certified: {from: 0.0}\n";
  }
  const Scenario s = load_scenario(file.string());
  fs::remove(file);
  const RunReport now = read_run(s, logs.current);
  const RunReport old = read_run(s, logs.version1);
  EXPECT_EQ(old.undecodable, 0);
  ASSERT_EQ(old.lyapunov.size(), static_cast<std::size_t>(kStates));
  ASSERT_EQ(now.lyapunov.size(), old.lyapunov.size());
  for (std::size_t i = 0; i < old.lyapunov.size(); ++i) {
    EXPECT_EQ(old.lyapunov[i].t, now.lyapunov[i].t) << i;
    EXPECT_EQ(old.lyapunov[i].v, now.lyapunov[i].v) << i;
    EXPECT_EQ(old.lyapunov[i].status, now.lyapunov[i].status) << i;
    EXPECT_EQ(old.lyapunov[i].law, now.lyapunov[i].law) << i;
  }
  const std::string summary = format_summary(s, old);
  EXPECT_EQ(replaced(summary, logs.version1, "LOG"),
            replaced(format_summary(s, now), logs.current, "LOG"));
  EXPECT_NE(summary.find("(Koditschek (1987), sec. 4.2.1, Theorem 3, eq. 20)"), std::string::npos)
      << summary;
  const auto checks_old = check_expectations(s, old);
  const auto checks_now = check_expectations(s, now);
  ASSERT_EQ(checks_old.size(), checks_now.size());
  for (std::size_t i = 0; i < checks_old.size(); ++i) {
    EXPECT_TRUE(checks_old[i].pass) << checks_old[i].name << ": " << checks_old[i].detail;
    EXPECT_EQ(checks_old[i].name, checks_now[i].name);
  }
}

}  // namespace
}  // namespace arm::launch
