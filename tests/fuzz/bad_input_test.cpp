// Bad input a fuzzer does not judge by itself: a packet whose length does not match the message it
// encodes (the nodes must refuse trailing and missing bytes, not decode a prefix), and the
// loaders' errors for malformed files, which must name the file, the key and the reason.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm/messages/decode.hpp"
#include "arm/model/loaders.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_directory_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/contact_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/objective_term_t.hpp"
#include "arm_msgs/obstacle_t.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/provenance_t.hpp"
#include "arm_msgs/reference_knot_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "arm_msgs/supervisor_event_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "log_reader.hpp"
#include "objective_input.hpp"

namespace {

namespace fs = std::filesystem;

template <typename T>
std::vector<char> encode(const T& m) {
  std::vector<char> buf(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return buf;
}

// ---- packet length ---------------------------------------------------------------------------

template <typename T>
class PacketLength : public ::testing::Test {};
using AllTypes = ::testing::Types<
    arm_msgs::arm_command_t, arm_msgs::arm_directory_t, arm_msgs::arm_state_t, arm_msgs::contact_t,
    arm_msgs::controller_select_t, arm_msgs::controller_status_t, arm_msgs::lyapunov_report_t,
    arm_msgs::objective_term_t, arm_msgs::obstacle_t, arm_msgs::plan_status_t,
    arm_msgs::planner_request_t, arm_msgs::provenance_t, arm_msgs::reference_knot_t,
    arm_msgs::reference_trajectory_t, arm_msgs::refusal_t, arm_msgs::sim_control_t,
    arm_msgs::stall_event_t, arm_msgs::supervisor_event_t, arm_msgs::task_objective_t>;
TYPED_TEST_SUITE(PacketLength, AllTypes);

// messages::decode, which every node and armlog decode with, accepts exactly the encoded length:
// one byte more or one byte less is refused with a reason (lcm-gen's decode() alone returns the
// bytes it used and would accept the trailing byte).
TYPED_TEST(PacketLength, OnlyTheExactEncodedLengthDecodes) {
  const TypeParam m{};  // value-initialised: every count 0, every string empty
  std::vector<char> buf = encode(m);
  const int n = static_cast<int>(buf.size());
  EXPECT_TRUE(arm::messages::decode<TypeParam>(buf.data(), n));
  buf.push_back('\0');
  std::string why;
  EXPECT_FALSE(arm::messages::decode<TypeParam>(buf.data(), n + 1, &why)) << "trailing byte";
  EXPECT_FALSE(why.empty());
  why.clear();
  EXPECT_FALSE(arm::messages::decode<TypeParam>(buf.data(), n - 1, &why)) << "missing byte";
  EXPECT_FALSE(why.empty());
  // lcm-gen's own decode takes the prefix: the check above is what refuses it.
  TypeParam raw{};
  EXPECT_EQ(raw.decode(buf.data(), 0, n + 1), n);
}

// The starting corpus is in step with messages/*.lcm: every tests/fuzz/corpus/msg_<type>/ file
// decodes as its type (a changed .lcm file changes the fingerprint; then rerun fuzz_corpus_gen).
TYPED_TEST(PacketLength, EverySeedOfTheTypeDecodes) {
  const fs::path dir = fs::path(ARM_FUZZ_CORPUS) / ("msg_" + std::string(TypeParam::getTypeName()));
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  int seeds = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    std::string why;
    EXPECT_TRUE(
        arm::messages::decode<TypeParam>(bytes.data(), static_cast<int>(bytes.size()), &why))
        << e.path() << ": " << why;
    ++seeds;
  }
  EXPECT_GE(seeds, 1);
}

// The controller's objective input (ObjectiveInput::receive, the whole ARM_OBJECTIVE path)
// refuses a valid objective followed by one extra byte as REASON_DECODE_FAILED and accepts it
// without the byte.
TEST(PacketLengthOnANodePath, ObjectiveWithATrailingByteIsRefusedAsDecodeFailed) {
  const auto robot = arm::model::load_robot("planar_2link", {fs::path(ARM_SHARE_DIR) / "robots"});
  arm_msgs::task_objective_t m{};
  m.sender_id = 7;
  m.objective_id = 1;
  m.goal_kind = arm_msgs::task_objective_t::GOAL_TASK_POSITION;
  m.goal_position[0] = 0.8;
  m.goal_quaternion[0] = 1.0;
  m.num_terms = 1;
  arm_msgs::objective_term_t t{};
  t.kind = arm_msgs::objective_term_t::TERM_ENDPOINT_QUADRATIC;
  t.space = arm_msgs::objective_term_t::SPACE_TASK;
  t.weight = 1.0;
  m.terms = {t};
  std::vector<char> buf = encode(m);
  buf.push_back('x');
  arm::controller::ObjectiveInput input(robot.model);
  const auto longer = input.receive(buf.data(), static_cast<int>(buf.size()));
  EXPECT_EQ(longer.kind, arm::controller::ObjectiveInput::Outcome::Kind::kRefused);
  EXPECT_EQ(longer.reason_code, arm_msgs::refusal_t::REASON_DECODE_FAILED) << longer.text;
  const auto exact = input.receive(buf.data(), static_cast<int>(buf.size()) - 1);
  EXPECT_EQ(exact.kind, arm::controller::ObjectiveInput::Outcome::Kind::kAccepted) << exact.text;
}

// ---- malformed files -------------------------------------------------------------------------

// A file in a scratch directory, loaded by `load`; the ModelError's text.
class MalformedFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("arm_fuzz_bad_input_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
    fs::copy_file(fs::path(ARM_SHARE_DIR) / "robots" / "planar_2link.urdf",
                  dir_ / "planar_2link.urdf", fs::copy_options::overwrite_existing);
  }
  void TearDown() override { fs::remove_all(dir_); }
  template <typename Load>
  std::string error_of(const std::string& name, const std::string& text, Load load) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    try {
      load(p);
    } catch (const arm::model::ModelError& e) {
      return e.what();
    }
    return "";
  }
  std::string dh_error(const std::string& text) {
    return error_of("table_dh.yaml", text,
                    [](const fs::path& p) { (void)arm::model::load_dh_file(p); });
  }
  std::string robot_error(const std::string& text) {
    return error_of("robot.yaml", text,
                    [](const fs::path& p) { (void)arm::model::load_robot(p.string(), {}); });
  }
  fs::path dir_;
};

const std::string kRow =
    "{type: revolute, a: 0.5, alpha: 0, d: 0, theta: 0, mass: 1, com: [0, 0, 0], "
    "inertia: [0.1, 0.1, 0.1, 0, 0, 0]";

TEST_F(MalformedFile, DhTableErrorsNameFileKeyAndReason) {
  EXPECT_EQ(dh_error("joints:\n  - " + kRow + "}\n"), "");
  const std::string typo = dh_error("joints:\n  - " + kRow + ", velocty: 3}\n");
  EXPECT_NE(typo.find("table_dh.yaml"), std::string::npos) << typo;
  EXPECT_NE(typo.find("'joints[0].velocty'"), std::string::npos) << typo;
  EXPECT_NE(typo.find("unknown key"), std::string::npos) << typo;
  const std::string top = dh_error("joint: []\n");
  EXPECT_NE(top.find("'joint'"), std::string::npos) << top;
  const std::string number = dh_error(
      "joints:\n  - {type: revolute, a: long, alpha: 0, d: 0, theta: 0, mass: 1, com: [0, 0, 0], "
      "inertia: [0.1, 0.1, 0.1, 0, 0, 0]}\n");
  EXPECT_NE(number.find("'joints[0].a'"), std::string::npos) << number;
  EXPECT_NE(number.find("finite number"), std::string::npos) << number;
  const std::string missing = dh_error("joints:\n  - {type: revolute}\n");
  EXPECT_NE(missing.find("'joints[0].a' is missing"), std::string::npos) << missing;
  const std::string kind = dh_error("joints:\n  - {type: hinge}\n");
  EXPECT_NE(kind.find("'joints[0].type'"), std::string::npos) << kind;
  EXPECT_NE(kind.find("'revolute' or 'prismatic'"), std::string::npos) << kind;
  const std::string row = dh_error("joints:\n  - 3\n");
  EXPECT_NE(row.find("'joints[0]' must be a mapping"), std::string::npos) << row;
}

// A key that is not a scalar used to escape the loaders as yaml-cpp's TypedBadConversion (no
// file, no key).
TEST_F(MalformedFile, ANonScalarKeyInARobotFileIsAnErrorNamingFileMappingAndLine) {
  const std::string e = robot_error(
      "model: {urdf: planar_2link.urdf}\nactuators:\n  - {joint: joint1, [x]: 1}\n  - {joint: "
      "joint2}\n");
  EXPECT_NE(e.find("robot.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("'actuators[0]'"), std::string::npos) << e;
  EXPECT_NE(e.find("not a name (line 3)"), std::string::npos) << e;
}

TEST_F(MalformedFile, NegativeLimitsAndKeysGivenTwiceAreRefusedNamingFileAndKey) {
  const std::string effort = dh_error("joints:\n  - " + kRow + ", effort: -5}\n");
  EXPECT_NE(effort.find("table_dh.yaml: key 'joints[0].effort' must be > 0, got -5"),
            std::string::npos)
      << effort;
  const std::string twice =
      robot_error("model: {urdf: planar_2link.urdf}\nmodel: {urdf: other.urdf}\n");
  EXPECT_NE(twice.find("robot.yaml: key 'model' is given twice (lines 1 and 2)"), std::string::npos)
      << twice;
  const std::string gear = robot_error(
      "model: {urdf: planar_2link.urdf}\nactuators:\n  - {joint: joint1, gear_ratio: -3}\n  - "
      "{joint: joint2}\n");
  EXPECT_NE(gear.find("key 'actuators[0].gear_ratio' must be > 0, got -3"), std::string::npos)
      << gear;
}

// The hostile seeds of the corpus (corpus_gen's write_hostile: a URDF loop, unreadable inertial
// values, a negative effort, a path as scenario name, a key given twice, initial_q out of
// range) are each refused with an error naming the file; before, the loop crashed the loader
// and the others loaded. The damaged logs are read up to the damage, which is reported.
TEST(HostileSeeds, EachIsRefusedNamingItsFile) {
  int seeds = 0;
  for (const char* harness : {"urdf", "dh_table", "scenario", "log_reader"}) {
    for (const auto& e : fs::directory_iterator(fs::path(ARM_FUZZ_CORPUS) / harness)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("hostile_", 0) != 0) continue;
      ++seeds;
      SCOPED_TRACE(e.path().string());
      std::string error;
      try {
        if (std::string(harness) == "urdf") {
          (void)arm::model::load_urdf_file(e.path());
        } else if (std::string(harness) == "dh_table") {
          (void)arm::model::load_dh_file(e.path());
        } else if (std::string(harness) == "scenario") {
          (void)arm::launch::load_scenario(e.path().string());
        } else {
          arm::armlog::LogReader reader(e.path().string(), false);
          arm::armlog::Event event;
          while (reader.next(event)) {
          }
          ASSERT_EQ(reader.damage().size(), 1U);
          error = arm::armlog::describe(e.path().string(), reader.damage()[0]);
        }
      } catch (const std::exception& x) {
        error = x.what();
      }
      EXPECT_NE(error.find(e.path().string()), std::string::npos) << "accepted, or: " << error;
    }
  }
  EXPECT_GE(seeds, 11);
}

}  // namespace
