// The log's provenance (provenance_t, launch/sim/provenance.hpp): a BusLog given it writes it as
// its first event, before anything dispatched from the bus; armlog info prints it readably (the
// file texts only with --texts), in JSON too, and the run report (the launcher's summary) names
// the build; a damaged provenance payload is a malformed message in armlog info and the report,
// as any other damaged message is, not log damage. Exact comparisons: every field is a copy of
// a file or a string, and the SHA-256 of "abc" is the FIPS 180-2 test vector.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm/messages/decode.hpp"
#include "arm_msgs/provenance_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "bus_log.hpp"
#include "commands.hpp"
#include "log_reader.hpp"
#include "provenance.hpp"
#include "run_report.hpp"
#include "temp_path.hpp"

namespace arm::launch {
namespace {

namespace fs = std::filesystem;

const fs::path kScenario = fs::path(ARM_SHARE_DIR) / "scenarios" / "pd_setpoint_pendulum.yaml";

std::string file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<armlog::Event> events(const std::string& path) {
  armlog::LogReader reader(path, false);
  std::vector<armlog::Event> out;
  armlog::Event e;
  while (reader.next(e)) out.push_back(e);
  return out;
}

// A log as arm-sim writes one: the provenance, then one message from the bus. `damage`, if
// set, replaces the provenance payload's bytes at that offset with a string length of
// 0x7FFFFFFF (a string that runs past the payload).
std::string write_log(const Scenario& s, const std::string& stem, int damage = -1) {
  const std::string path = arm::test::unique_temp_path(stem, ".lcm").string();
  lcm::LCM lcm("memq://");
  EXPECT_TRUE(lcm.good());
  {
    logger::BusLogOptions o;
    o.overwrite = true;
    logger::BusLog log(lcm, path, o);
    arm_msgs::sim_control_t m{};
    m.sender_id = 7;
    m.request_id = 1;
    m.action = arm_msgs::sim_control_t::ACTION_PAUSE;
    lcm.publish(s.channel_prefix() + "/SIM_CONTROL", &m);  // queued: dispatched below
    if (damage < 0) {
      write_provenance(log, s, "provenance_log_test", "in-process test");
    } else {
      const arm_msgs::provenance_t p = make_provenance(s, "provenance_log_test", "", 11);
      std::vector<std::uint8_t> b(static_cast<std::size_t>(p.getEncodedSize()));
      EXPECT_EQ(p.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
      for (int i = 0; i < 4; ++i)
        b[static_cast<std::size_t>(damage + i)] = static_cast<std::uint8_t>(i == 0 ? 0x7F : 0xFF);
      EXPECT_TRUE(log.write(provenance_channel(s), b.data(), b.size()));
    }
    while (lcm.handleTimeout(0) > 0) {
    }
    EXPECT_EQ(log.events(), 2);
  }
  return path;
}

TEST(Provenance, Sha256IsTheFipsTestVector) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Provenance, IsTheLogsFirstEventAndHoldsTheFilesAndTheBuild) {
  const Scenario s = load_scenario(kScenario.string());
  const std::string path = write_log(s, "provenance_first");
  const auto ev = events(path);
  ASSERT_EQ(ev.size(), 2U);
  EXPECT_EQ(ev[0].channel, s.channel_prefix() + "/PROVENANCE");  // before what the bus delivered
  EXPECT_EQ(ev[1].channel, s.channel_prefix() + "/SIM_CONTROL");
  const auto m = messages::decode<arm_msgs::provenance_t>(ev[0].data.data(),
                                                          static_cast<int>(ev[0].data.size()));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->scenario_name, "pd_setpoint_pendulum");
  EXPECT_EQ(m->scenario_text, file_text(kScenario));
  EXPECT_EQ(m->scenario_sha256, sha256_hex(file_text(kScenario)));
  EXPECT_EQ(fs::path(m->scenario_path), fs::absolute(kScenario).lexically_normal());
  EXPECT_EQ(m->robot_name, "pendulum_1dof");
  EXPECT_EQ(m->robot_text, file_text(s.robot_description.file));
  EXPECT_EQ(m->robot_sha256, sha256_hex(m->robot_text));
  EXPECT_EQ(fs::path(m->description_path).filename(), "pendulum_1dof.urdf");
  EXPECT_EQ(m->description_sha256, sha256_hex(file_text(m->description_path)));
  EXPECT_EQ(m->actuators_assumed, 0);  // a robot file with sourced actuator data
  EXPECT_EQ(m->project_version, build_info().project_version);
  EXPECT_FALSE(m->project_version.empty());
  EXPECT_FALSE(m->source_revision.empty());  // a commit, or "unknown"
  EXPECT_EQ(m->writer, "provenance_log_test");
  EXPECT_EQ(m->run_mode, "in-process test");
  fs::remove(path);
}

TEST(Provenance, ArmlogInfoPrintsItReadablyAndTheTextsOnlyWhenAsked) {
  const Scenario s = load_scenario(kScenario.string());
  const std::string path = write_log(s, "provenance_info");
  const std::string sha = sha256_hex(file_text(kScenario));
  std::ostringstream out, err;
  ASSERT_EQ(armlog::run_info({path, false, false, false}, out, err), 0) << err.str();
  const std::string text = out.str();
  EXPECT_NE(text.find("provenance (event #0 on pendulum_1dof/PROVENANCE, written by "
                      "provenance_log_test; run: in-process test):"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("  build     lyapunov-arm " + build_info().project_version +
                      ", source revision " + build_info().source_revision),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("  scenario  pd_setpoint_pendulum: " +
                      fs::absolute(kScenario).lexically_normal().string() + " (" +
                      std::to_string(file_text(kScenario).size()) + " bytes, sha256 " + sha + ")"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("actuator data from the robot file"), std::string::npos) << text;
  EXPECT_EQ(text.find("---- scenario file"), std::string::npos) << "texts without --texts";

  std::ostringstream with_texts, err2;
  ASSERT_EQ(armlog::run_info({path, false, false, true}, with_texts, err2), 0);
  EXPECT_NE(with_texts.str().find(file_text(kScenario)), std::string::npos);

  std::ostringstream js, err3;
  ASSERT_EQ(armlog::run_info({path, true, false, false}, js, err3), 0);
  const auto j = nlohmann::json::parse(js.str());
  ASSERT_EQ(j["provenance"].size(), 1U);
  EXPECT_EQ(j["provenance"][0]["scenario_sha256"], sha);
  EXPECT_EQ(j["provenance"][0]["scenario_name"], "pd_setpoint_pendulum");
  EXPECT_FALSE(j["provenance"][0].contains("scenario_text"));
  EXPECT_EQ(j["provenance_malformed"], 0);

  const RunReport r = read_run(s, path);
  ASSERT_TRUE(r.provenance);
  EXPECT_EQ(r.provenance->scenario_sha256, sha);
  const std::string summary = format_summary(s, r);
  EXPECT_NE(summary.find("  provenance: lyapunov-arm " + build_info().project_version),
            std::string::npos)
      << summary;
  EXPECT_EQ(summary.find("is not the scenario file the log ran"), std::string::npos) << summary;
  fs::remove(path);
}

// The first string (writer) starts after the fingerprint and the header: byte 8 + 3 x 8.
TEST(Provenance, ADamagedOneIsAMalformedMessageAsOtherDamagedMessagesAre) {
  const Scenario s = load_scenario(kScenario.string());
  const std::string path = write_log(s, "provenance_damaged", 32);
  std::ostringstream out, err;
  // Malformed messages are not log damage: exit 0, counted on their channel.
  EXPECT_EQ(armlog::run_info({path, false, false, false}, out, err), 0) << err.str();
  const std::string text = out.str();
  EXPECT_NE(text.find("provenance: 1 malformed PROVENANCE message (see the channel below), none "
                      "readable"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("  1 malformed messages (not counted above), the first at event #0 (byte "
                      "offset 0): provenance_t payload: does not decode as provenance_t"),
            std::string::npos)
      << text;
  std::ostringstream js, err2;
  ASSERT_EQ(armlog::run_info({path, true, false, false}, js, err2), 0);
  const auto j = nlohmann::json::parse(js.str());
  EXPECT_EQ(j["provenance_malformed"], 1);
  EXPECT_TRUE(j["provenance"].empty());

  const RunReport r = read_run(s, path);
  EXPECT_FALSE(r.provenance);
  EXPECT_EQ(r.provenance_malformed, 1);
  EXPECT_NE(format_summary(s, r).find("provenance: 1 malformed PROVENANCE message(s)"),
            std::string::npos);
  fs::remove(path);
}

}  // namespace
}  // namespace arm::launch
