// The viewer bridge without a browser: messages to the page's JSON, the page's commands to bus
// requests, bad input answered and counted, and the replay's time index over a log.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <limits>
#include <string>
#include <vector>

#include "arm/controller/plugin_loader.hpp"
#include "arm/model/loaders.hpp"
#include "arm_geometry.hpp"
#include "arm_msgs/contact_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "feed.hpp"
#include "log_index.hpp"
#include "mesh_arm.hpp"
#include "message_json.hpp"
#include "page_commands.hpp"
#include "session_info.hpp"
#include "temp_path.hpp"

namespace {

using arm::viewer::PageError;
using arm::viewer::ViewerMode;
using nlohmann::json;

arm_msgs::arm_state_t two_link_state(double t, double q0) {
  arm_msgs::arm_state_t s{};
  s.utime = s.sim_utime = std::llround(t * 1e6);
  s.sender_id = 7;
  s.seq = 0;
  s.step_count = 0;
  s.last_command_seq = -1;
  s.last_command_sender_id = 0;
  s.applied_mode = 0;
  s.arm_flags =
      int{arm_msgs::arm_state_t::ARM_FLAG_LOCKSTEP} | int{arm_msgs::arm_state_t::ARM_FLAG_PAUSED};
  s.num_commands_applied = s.num_commands_refused = s.num_watchdog_trips = 0;
  s.num_joints = 2;
  s.joint_names = {"joint1", "joint2"};
  s.q = {q0, 0.5};
  s.qd = {0.0, std::numeric_limits<double>::quiet_NaN()};
  for (auto* v : {&s.motor_q, &s.motor_qd, &s.tau_measured, &s.tau_applied, &s.voltage_applied,
                  &s.motor_current})
    *v = {0.0, 0.0};
  s.joint_flags = {0, 0};
  return s;
}

template <class Message>
std::vector<std::uint8_t> encode(const Message& s) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(s.getEncodedSize()));
  s.encode(out.data(), 0, static_cast<int>(out.size()));
  return out;
}

std::unique_ptr<arm::viewer::ArmGeometry> two_link() {
  auto d = arm::model::load_robot("planar_2link", arm::model::robot_search_path(""));
  return std::make_unique<arm::viewer::ArmGeometry>(d.model);
}

TEST(ViewerMessageJson, StateCarriesFieldsFlagNamesAndNonFiniteAsNull) {
  const json j = arm::viewer::state_json(two_link_state(1.25, 0.1));
  EXPECT_EQ(j["type"], "state");
  EXPECT_DOUBLE_EQ(j["t"].get<double>(), 1.25);
  EXPECT_DOUBLE_EQ(j["q"][0].get<double>(), 0.1);
  EXPECT_EQ(arm::viewer::to_text(j["qd"]), "[0.0,null]");  // NaN on the bus is null on the page
  EXPECT_EQ(j["flags"], json::array({"PAUSED", "LOCKSTEP"}));
  EXPECT_TRUE(j["paused"].get<bool>());
  EXPECT_FALSE(j["watchdog"].get<bool>());
  EXPECT_NO_THROW((void)arm::viewer::to_text(j));
}

TEST(ViewerMessageJson, StateCarriesTheSessionNonceAsHexText) {
  auto s = two_link_state(1.0, 0.1);
  s.session_nonce = -2;  // all 64 bits matter: a JavaScript number would round them
  EXPECT_EQ(arm::viewer::state_json(s)["session_nonce"], "fffffffffffffffe");
}

// The plant's contacts go to the page as drawn: per point the link, what it touches, the point,
// the normal and the force in the base frame, SI units; a state without contacts has an empty
// list. Exact: the values are copied.
TEST(ViewerMessageJson, StateCarriesItsContactPointsAndForces) {
  auto s = two_link_state(1.0, 0.1);
  EXPECT_EQ(arm::viewer::state_json(s)["contacts"], json::array());
  arm_msgs::contact_t c{};
  c.link = 1;
  c.other_kind = arm_msgs::contact_t::OTHER_OBSTACLE;
  c.other = 7;
  for (int i = 0; i < 3; ++i) {
    c.position[i] = 0.1 * (i + 1);
    c.normal[i] = i == 1 ? -1.0 : 0.0;
    c.force[i] = i == 1 ? -25.0 : 0.5;
  }
  c.depth = 5e-5;
  c.normal_force = 25.0;
  s.num_contacts = 1;
  s.contacts = {c};
  const json j = arm::viewer::state_json(s)["contacts"];
  ASSERT_EQ(j.size(), 1U);
  EXPECT_EQ(j[0]["link"], 1);
  EXPECT_EQ(j[0]["other_kind"], "obstacle");
  EXPECT_EQ(j[0]["other"], 7);
  EXPECT_EQ(j[0]["position"], json::array({0.1, 0.2, 0.1 * 3}));
  EXPECT_EQ(j[0]["normal"], json::array({0.0, -1.0, 0.0}));
  EXPECT_EQ(j[0]["force"], json::array({0.5, -25.0, 0.5}));
  EXPECT_EQ(j[0]["depth"], 5e-5);
  EXPECT_EQ(j[0]["normal_force"], 25.0);
  s.num_contacts = 0;  // the count rules, as for every array of the bus
  EXPECT_EQ(arm::viewer::state_json(s)["contacts"], json::array());
}

// Sender ids are drawn at random over 63 bits; as JSON numbers the page would round them to
// 53 bits and take two senders for one. Exact: the text is the id's decimal digits.
TEST(ViewerMessageJson, SenderIdsComeAsExactDecimalText) {
  auto s = two_link_state(1.0, 0.1);
  s.sender_id = (std::int64_t{1} << 62) + 1;  // 2^62 + 1: a double holds 2^62 only
  EXPECT_EQ(arm::viewer::state_json(s)["sender_id"], "4611686018427387905");
  EXPECT_EQ(arm::viewer::id_json(-1), "-1");
}

// controller_status_t expands every gain ("kd[j]", "K[i,j]"); the page gets them back in the
// law's own shapes. Exact comparisons: the values are copied, not computed.
TEST(ViewerMessageJson, GainsComeInTheLawsShapesADiagonalAsAVector) {
  std::vector<std::string> names{"alpha", "kd[0]", "kd[1]", "kd[2]"};
  std::vector<double> values{0.5, 1.0, 2.0, 3.0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      names.push_back(fmt::format("Kp[{},{}]", i, j));
      values.push_back(i == j ? 10.0 * (i + 1) : 0.0);
      names.push_back(fmt::format("M[{},{}]", i, j));
      values.push_back(i == j ? 1.0 : 1.2e-5);
    }
  const json g = arm::viewer::gains_json(names, values);
  ASSERT_EQ(g.size(), 4U);
  EXPECT_EQ(g[0], json({{"name", "alpha"}, {"shape", "scalar"}, {"values", {0.5}}}));
  EXPECT_EQ(g[1], json({{"name", "kd"}, {"shape", "vector"}, {"values", {1.0, 2.0, 3.0}}}));
  EXPECT_EQ(g[2], json({{"name", "Kp"}, {"shape", "diagonal"}, {"values", {10.0, 20.0, 30.0}}}));
  EXPECT_EQ(g[3]["shape"], "matrix");
  ASSERT_EQ(g[3]["values"].size(), 3U);
  EXPECT_EQ(g[3]["values"][1], json({1.2e-5, 1.0, 1.2e-5}));
}

TEST(ViewerMessageJson, StatusGainsFollowTheParamCount) {
  arm_msgs::controller_status_t c{};
  c.num_params = 2;  // a third name on the wire beyond num_params is not shown
  c.param_names = {"kp[0,0]", "kd", "extra"};
  c.param_values = {4.0, 0.25, 9.0};
  const json g = arm::viewer::status_json(c)["gains"];
  EXPECT_EQ(g, json::parse(R"([{"name":"kp","shape":"diagonal","values":[4.0]},
                                {"name":"kd","shape":"scalar","values":[0.25]}])"));
}

TEST(ViewerMessageJson, InvalidUtf8FromTheBusIsReplacedNotThrown) {
  arm_msgs::refusal_t r{};
  r.reason = "bad \xff byte";
  EXPECT_NE(arm::viewer::to_text(arm::viewer::refusal_json(r)).find("bad"), std::string::npos);
}

TEST(ViewerGeometry, FramesAreTheModelsForwardKinematicsAndNullForBadQ) {
  auto g = two_link();
  const json f = g->frames({0.3, -0.2});
  ASSERT_EQ(f.size(), static_cast<std::size_t>(g->dof()) + 1);  // bodies, then end effector
  const Eigen::Vector3d ee = g->end_effector_position({0.3, -0.2});
  EXPECT_NEAR(f.back()[0].get<double>(), ee.x(), 1e-12);
  EXPECT_NEAR(f.back()[2].get<double>(), ee.z(), 1e-12);
  EXPECT_TRUE(g->frames({0.3}).is_null());
  EXPECT_TRUE(g->frames({0.3, std::numeric_limits<double>::infinity()}).is_null());
  EXPECT_EQ(g->description()["bodies"].size(), 2U);
}

// The meshed arm (tests/support/mesh_arm.hpp): the description carries link 1's visual mesh
// (the COLLADA box of 4800 triangles, under the cap: sent whole, its coordinates the model's,
// exact) and each collision hull as a "mesh" shape (8 vertices, 12 triangles); planar_2link's
// primitives stay boxes. A mesh above the cap is decimated to at most the cap, keeps vertices of
// its own and more than half its extent (the cap 100 of 4800 triangles needs a coarse grid).
TEST(ViewerGeometry, TheDescriptionCarriesVisualMeshesAndCollisionHulls) {
  const auto root = arm::test::unique_temp_path("viewer_mesh_arm");
  std::filesystem::remove_all(root);
  const auto robot = arm::model::load_robot(arm::test::write_mesh_arm(root).string(), {});
  std::filesystem::remove_all(root);
  const arm::viewer::ArmGeometry g(robot.model);
  const json d = g.description();
  const json& link1 = d["bodies"][0];
  ASSERT_EQ(link1["visual_meshes"].size(), 1U);
  const json& visual = link1["visual_meshes"][0];
  const auto& mesh = robot.model.bodies[0].visual[0];
  EXPECT_EQ(visual["kind"], "mesh");
  ASSERT_EQ(visual["triangles"].size(), 3 * mesh.triangles.size());
  ASSERT_EQ(visual["vertices"].size(), 3 * mesh.vertices.size());
  EXPECT_EQ(visual["source_triangles"], mesh.triangles.size());
  EXPECT_EQ(visual["vertices"][3].get<double>(), mesh.vertices[1].x());
  EXPECT_EQ(visual["triangles"][5].get<int>(), mesh.triangles[1][2]);
  for (const json& body : d["bodies"]) {
    ASSERT_EQ(body["shapes"].size(), 1U);
    EXPECT_EQ(body["shapes"][0]["kind"], "mesh");
    EXPECT_EQ(body["shapes"][0]["vertices"].size(), 3U * 8);
    EXPECT_EQ(body["shapes"][0]["triangles"].size(), 3U * 12);
  }
  EXPECT_EQ(d["base_shapes"][0]["kind"], "mesh");
  EXPECT_TRUE(d["bodies"][1]["visual_meshes"].empty());
  EXPECT_EQ(two_link()->description()["bodies"][0]["shapes"][0]["kind"], "box");

  const auto small = arm::viewer::decimated_mesh(mesh, 100);
  EXPECT_LE(small.triangles.size(), 100U);
  EXPECT_GT(small.triangles.size(), 0U);
  Eigen::Vector3d lo = small.vertices.front(), hi = lo;
  for (const auto& v : small.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const arm::test::MeshArmBoxes b;
  EXPECT_GT((hi - lo).minCoeff(), 0.5 * (b.link1_hi - b.link1_lo).minCoeff());
  for (const auto& v : small.vertices) {  // each kept vertex is one of the mesh's (exact)
    EXPECT_NE(std::find(mesh.vertices.begin(), mesh.vertices.end(), v), mesh.vertices.end());
  }
}

// The page's law list is the registry the viewer was given: with a plugin loaded (arm-viewer
// --plugin), its law and its parameters are offered beside the built-in ones; without, not.
TEST(ViewerSessionInfo, LiveHelloOffersAPluginsLawBesideTheBuiltInOnes) {
  const auto with_plugin = arm::controller::registry_with_plugins({ARM_CUSTOM_LAW_PLUGIN});
  const auto names = [](const json& hello) {
    std::vector<std::string> out;
    for (const auto& l : hello.at("laws")) out.push_back(l.at("name").get<std::string>());
    return out;
  };
  const json hello = arm::viewer::hello_json(ViewerMode::kLive, "planar_2link", json::object(),
                                             json::object(), *with_plugin);
  const auto listed = names(hello);
  EXPECT_EQ(listed, with_plugin->names());
  const auto law = std::find_if(hello.at("laws").begin(), hello.at("laws").end(),
                                [](const json& l) { return l.at("name") == "bounded_spring_pd"; });
  ASSERT_NE(law, hello.at("laws").end());
  std::vector<std::string> params;
  for (const auto& p : law->at("params")) params.push_back(p.at("name").get<std::string>());
  EXPECT_EQ(params, (std::vector<std::string>{"kp", "kd", "width"}));
  EXPECT_NE(std::find(listed.begin(), listed.end(), "pd_gravity"), listed.end());

  const auto built_in = names(arm::viewer::hello_json(ViewerMode::kLive, "planar_2link", {}));
  EXPECT_EQ(std::find(built_in.begin(), built_in.end(), "bounded_spring_pd"), built_in.end());
  EXPECT_EQ(built_in.size() + 1, listed.size());
  // A replay offers no law to swap to, plugin or not.
  EXPECT_TRUE(arm::viewer::hello_json(ViewerMode::kReplay, "planar_2link", json::object(),
                                      json::object(), *with_plugin)
                  .at("laws")
                  .empty());
}

TEST(ViewerPageCommands, SelectBecomesTheControllerSelectArmctlSends) {
  const auto c = arm::viewer::parse_page_command(
      R"({"cmd":"select","id":5,"law":"pd_gravity","gains":{"kp":100,"kd[1]":2.5}})",
      ViewerMode::kLive, nullptr);
  const auto& r = std::get<arm::viewer::BusRequest>(c.action);
  EXPECT_EQ(r.channel_name, "CONTROLLER_SELECT");
  const auto& m = std::get<arm_msgs::controller_select_t>(r.message);
  EXPECT_EQ(m.action, arm_msgs::controller_select_t::ACTION_SELECT);
  EXPECT_EQ(m.law_name, "pd_gravity");
  ASSERT_EQ(m.num_params, 2);
  EXPECT_EQ(m.param_names[0], "kd[1]");  // ordered by name, as armctl's parse_gain map gives
  EXPECT_DOUBLE_EQ(m.param_values[0], 2.5);
  EXPECT_GT(m.request_id, 0);
  EXPECT_EQ(c.id, 5);
}

// A gain in its shape (a diagonal's dof values) goes out as the name repeated, in order, as
// the controller reads a list; exact: the values are copied.
TEST(ViewerPageCommands, AGainListBecomesTheNameRepeatedInOrder) {
  const auto c = arm::viewer::parse_page_command(
      R"({"cmd":"select","law":"pd_gravity","gains":{"kp":[10,20,1.2e-5],"kd":1}})",
      ViewerMode::kLive, nullptr);
  const auto& m =
      std::get<arm_msgs::controller_select_t>(std::get<arm::viewer::BusRequest>(c.action).message);
  EXPECT_EQ(m.param_names, (std::vector<std::string>{"kd", "kp", "kp", "kp"}));
  EXPECT_EQ(m.param_values, (std::vector<double>{1.0, 10.0, 20.0, 1.2e-5}));
}

TEST(ViewerPageCommands, GoalWithObstaclesBecomesAPlannerRequest) {
  const auto c = arm::viewer::parse_page_command(
      R"({"cmd":"goal","position":[0.4,0,0.4],"method":"navigation",
          "obstacles":[{"shape":"sphere","position":[0.3,0.2,0.4],"dims":[0.1]},
                       {"shape":"box","position":[0,0,1],"dims":[0.1,0.2,0.3]}]})",
      ViewerMode::kLive, nullptr);
  const auto& m =
      std::get<arm_msgs::planner_request_t>(std::get<arm::viewer::BusRequest>(c.action).message);
  EXPECT_EQ(m.goal_kind, arm_msgs::planner_request_t::GOAL_TASK_POSITION);
  EXPECT_EQ(m.method, "navigation");
  ASSERT_EQ(m.num_obstacles, 2);
  EXPECT_EQ(m.obstacles[0].shape, arm_msgs::obstacle_t::SHAPE_SPHERE);
  EXPECT_DOUBLE_EQ(m.obstacles[0].dims[0], 0.1);
  EXPECT_EQ(m.obstacles[1].shape, arm_msgs::obstacle_t::SHAPE_BOX);
  EXPECT_DOUBLE_EQ(m.obstacles[1].dims[2], 0.3);
}

TEST(ViewerPageCommands, SimControlAndSetPointUseTheNewestState) {
  const auto state = two_link_state(0.0, 0.0);
  const auto step =
      arm::viewer::parse_page_command(R"({"cmd":"step","n":10})", ViewerMode::kLive, nullptr);
  const auto& s =
      std::get<arm_msgs::sim_control_t>(std::get<arm::viewer::BusRequest>(step.action).message);
  EXPECT_EQ(s.action, arm_msgs::sim_control_t::ACTION_STEP);
  EXPECT_EQ(s.step_count, 10);
  const auto sp = arm::viewer::parse_page_command(R"({"cmd":"set_point","q":[0.1,0.2]})",
                                                  ViewerMode::kLive, &state);
  const auto& r = std::get<arm_msgs::reference_trajectory_t>(
      std::get<arm::viewer::BusRequest>(sp.action).message);
  EXPECT_EQ(r.joint_names, state.joint_names);
  EXPECT_DOUBLE_EQ(r.knots.at(0).q.at(1), 0.2);
}

TEST(ViewerPageCommands, BadInputIsAPageErrorThatSaysWhat) {
  auto error_of = [](const std::string& text, ViewerMode mode = ViewerMode::kLive) {
    const auto state = two_link_state(0.0, 0.0);
    try {
      (void)arm::viewer::parse_page_command(text, mode, &state);
    } catch (const PageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("{not json").find("malformed JSON"), std::string::npos);
  EXPECT_NE(error_of("[1,2]").find("JSON object"), std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"fly"})").find("unknown command 'fly'"), std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":5})").find("\"cmd\""), std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"select","law":"x","gains":{"kp":null}})").find("gain 'kp'"),
            std::string::npos);  // the page's NaN arrives as null
  EXPECT_NE(error_of(R"({"cmd":"select","law":"x","gains":{"kp":1e999}})"), "no error");
  EXPECT_NE(error_of(R"({"cmd":"select","law":"x","gains":{"kp":[1,"a"]}})").find("gain 'kp'[1]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"select","law":"x","gains":{"kp":[]}})").find("no values"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"set_point","q":[0.1]})").find("2 joints"), std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"goal","position":[1,2]})").find("x,y,z"), std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"goal","position":[1,2,3],"obstacles":[{"shape":"sphere",
                         "position":[0,0,0],"dims":[-1]}]})")
                .find("must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"step","n":0})").find("whole number"), std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"seek","t":"soon"})", ViewerMode::kReplay).find("number"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"speed","value":1000})", ViewerMode::kReplay).find("0.01..100"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"select","law":"x"})", ViewerMode::kReplay).find("unknown command"),
            std::string::npos);  // no bus in replay
}

TEST(ViewerPageInput, CountsBadInputAndAnswersWithTheErrorAndTheId) {
  arm::viewer::PageInput input(ViewerMode::kLive);
  const auto bad = input.read(R"({"cmd":"warp","id":42})", nullptr);
  EXPECT_FALSE(bad.command.has_value());
  EXPECT_EQ(bad.reply["ok"], false);
  EXPECT_EQ(bad.reply["id"], 42);
  EXPECT_NE(bad.reply["error"].get<std::string>().find("warp"), std::string::npos);
  (void)input.read("\x01\x02 not json", nullptr);
  (void)input.read(std::string(100000, '['), nullptr);  // too large: refused before parsing
  EXPECT_EQ(input.bad_inputs(), 3);
  EXPECT_TRUE(input.read(R"({"cmd":"pause"})", nullptr).command.has_value());
  EXPECT_EQ(input.bad_inputs(), 3);
}

TEST(ViewerFeed, KeepsTheNewestStateWithFramesAndCountsMalformedMessages) {
  arm::viewer::Feed feed(two_link());
  for (int k = 0; k < 5; ++k) {
    const auto bytes = encode(two_link_state(0.001 * k, 0.1 * k));
    feed.ingest("ARM_STATE", bytes.data(), static_cast<int>(bytes.size()));
  }
  const std::uint8_t garbage[] = {1, 2, 3};
  feed.ingest("ARM_STATE", garbage, 3);
  feed.ingest("LYAPUNOV", garbage, -1);
  feed.ingest("SOMETHING_ELSE", garbage, 3);  // not shown, not counted
  EXPECT_EQ(feed.malformed(), 2);
  const json batch = feed.drain();
  ASSERT_EQ(batch["items"].size(), 1U);  // one state per frame, the newest
  EXPECT_DOUBLE_EQ(batch["items"][0]["q"][0].get<double>(), 0.4);
  EXPECT_EQ(batch["items"][0]["frames"].size(), 3U);
  EXPECT_TRUE(feed.drain().is_null());
}

arm_msgs::lyapunov_report_t report_with_set_point(std::vector<double> q_d) {
  arm_msgs::lyapunov_report_t l{};
  l.law_name = "pd_setpoint";
  l.v_unit = "J";
  l.num_joints = static_cast<std::int32_t>(q_d.size());
  l.qd_desired.assign(q_d.size(), 0.0);
  l.q_desired = std::move(q_d);
  l.status = arm_msgs::lyapunov_report_t::CERT_CERTIFIED;
  return l;
}

// A set point from the command line or the scenario file never goes on ARM_REFERENCE; the
// controller's report carries it as q_d, so the page's joint-error plot has data.
TEST(ViewerFeed, JointErrorIsQMinusTheReportsSetPointWhenNoTrajectoryIsActive) {
  arm::viewer::Feed feed(two_link());
  const auto ingest = [&feed](const char* channel, const auto& m) {
    const auto bytes = encode(m);
    feed.ingest(channel, bytes.data(), static_cast<int>(bytes.size()));
  };
  ingest("ARM_STATE", two_link_state(0.0, 0.4));
  EXPECT_TRUE(feed.drain()["items"][0]["joint_error"].is_null());  // no q_d known yet

  ingest("LYAPUNOV", report_with_set_point({0.3, -0.2}));
  ingest("ARM_STATE", two_link_state(0.001, 0.4));
  const json e = feed.state_sample(two_link_state(0.001, 0.4))["joint_error"];
  ASSERT_EQ(e.size(), 2U);
  EXPECT_EQ(e[0].get<double>(), 0.4 - 0.3);  // the same subtraction: exact
  EXPECT_EQ(e[1].get<double>(), 0.5 - -0.2);

  // A task-encoding law reports no joint reference (num_joints = 0): no joint error.
  ingest("LYAPUNOV", report_with_set_point({}));
  EXPECT_TRUE(feed.state_sample(two_link_state(0.002, 0.4))["joint_error"].is_null());
  // A report for another arm size is not used either.
  ingest("LYAPUNOV", report_with_set_point({0.1, 0.2, 0.3}));
  EXPECT_TRUE(feed.state_sample(two_link_state(0.003, 0.4))["joint_error"].is_null());
  EXPECT_EQ(feed.malformed(), 0);

  // A report whose num_joints claims 2^31 - 1 joints in a 200-byte packet is refused before
  // decode() would allocate 32 GB for it (the fuzzer's finding), and the feed goes on.
  auto bytes = encode(report_with_set_point({0.3, -0.2}));
  // from the end: reason "" (int32 length 1 + NUL), status, qd_desired, q_desired, num_joints
  const std::size_t at = bytes.size() - 5 - 4 - 2 * 16 - 4;
  bytes[at] = 0x7f;
  bytes[at + 1] = bytes[at + 2] = bytes[at + 3] = 0xff;
  feed.ingest("LYAPUNOV", bytes.data(), static_cast<int>(bytes.size()));
  EXPECT_EQ(feed.malformed(), 1);
  ingest("LYAPUNOV", report_with_set_point({0.3, -0.2}));
  EXPECT_EQ(feed.state_sample(two_link_state(0.004, 0.4))["joint_error"][0].get<double>(),
            0.4 - 0.3);
}

arm_msgs::reference_trajectory_t two_knot_trajectory(std::int64_t id, std::int32_t version) {
  arm_msgs::reference_trajectory_t t{};
  t.sender_id = 11;
  t.trajectory_id = id;
  t.version = version;
  t.interpolation = arm_msgs::reference_trajectory_t::INTERP_CUBIC;
  t.num_joints = 2;
  t.joint_names = {"joint1", "joint2"};
  for (int k = 0; k < 2; ++k) {
    arm_msgs::reference_knot_t kn{};
    kn.t = 1.0 * k;
    kn.num_joints = 2;
    kn.q = {0.1 * k, 0.2 * k};
    kn.qd = {0.0, 0.0};
    kn.qdd = {0.0, 0.0};
    t.knots.push_back(kn);
  }
  t.num_knots = 2;
  return t;
}

// The planner re-sends its trajectory every 0.1 s; the feed decodes and draws a version once.
TEST(ViewerFeed, ATrajectoryResendIsSkippedAndANewVersionIsShown) {
  arm::viewer::Feed feed(two_link());
  const auto count_trajectories = [](const json& batch) {
    int n = 0;
    if (batch.is_null()) return 0;
    for (const auto& item : batch["items"]) n += item["type"] == "trajectory" ? 1 : 0;
    return n;
  };
  const auto v0 = encode(two_knot_trajectory(5, 0));
  feed.ingest("ARM_REFERENCE", v0.data(), static_cast<int>(v0.size()));
  EXPECT_EQ(count_trajectories(feed.drain()), 1);
  for (int k = 0; k < 3; ++k) feed.ingest("ARM_REFERENCE", v0.data(), static_cast<int>(v0.size()));
  EXPECT_EQ(count_trajectories(feed.drain()), 0);
  EXPECT_EQ(feed.resends_skipped(), 3);
  const auto v1 = encode(two_knot_trajectory(5, 1));
  feed.ingest("ARM_REFERENCE", v1.data(), static_cast<int>(v1.size()));
  EXPECT_EQ(count_trajectories(feed.drain()), 1);
  auto other = two_knot_trajectory(5, 1);
  other.sender_id = 12;  // another sender's trajectory with the same id is not a re-send
  const auto v2 = encode(other);
  feed.ingest("ARM_REFERENCE", v2.data(), static_cast<int>(v2.size()));
  EXPECT_EQ(count_trajectories(feed.drain()), 1);
  EXPECT_EQ(feed.resends_skipped(), 3);
  EXPECT_EQ(feed.malformed(), 0);
}

TEST(ViewerLogIndex, SeeksByIndexToTheStateLoggedAtATime) {
  const std::string path = arm::test::unique_temp_path("viewer_log_index_test", ".lcm").string();
  {
    lcm::LogFile log(path, "w");
    ASSERT_TRUE(log.good());
    for (int k = 0; k < 100; ++k) {
      const auto bytes = encode(two_link_state(0.01 * k, 0.001 * k));
      lcm::LogEvent ev{};
      ev.eventnum = k;
      ev.timestamp = 1000 + k;
      ev.channel = k == 50 ? "other/ARM_STATE" : "arm1/ARM_STATE";
      ev.datalen = static_cast<std::int32_t>(bytes.size());
      ev.data = const_cast<std::uint8_t*>(bytes.data());
      ASSERT_EQ(log.writeEvent(&ev), 0);
    }
  }
  const arm::viewer::LogIndex index(path, "");
  EXPECT_EQ(index.prefix(), "arm1");  // the first arm in the log
  EXPECT_EQ(index.entries().size(), 99U);
  EXPECT_DOUBLE_EQ(index.start(), 0.0);
  EXPECT_DOUBLE_EQ(index.end(), 0.99);
  const std::size_t n = index.count_until(0.425);  // states at 0.00 .. 0.42
  const auto last = index.last_of("ARM_STATE", n);
  ASSERT_TRUE(last.has_value());
  const auto bytes = index.payload(*last);
  arm_msgs::arm_state_t s{};
  ASSERT_EQ(s.decode(bytes.data(), 0, static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));
  EXPECT_EQ(s.sim_utime, 420000);
  EXPECT_DOUBLE_EQ(s.q[0], 0.042);
  EXPECT_THROW(arm::viewer::LogIndex(path, "nobody"), arm::viewer::LogIndexError);
  std::filesystem::remove(path);
}

// A log of lyapunov_report_t version 1 (citation had another name: the same bytes under another
// fingerprint, written here as the old fingerprint before the current body) replays as the
// current version: the index's payload decodes, and the page gets the citation.
TEST(ViewerLogIndex, AVersion1LyapunovReportReplaysAsTheCurrentVersion) {
  const std::string path =
      (arm::test::unique_temp_path("viewer_log_index_lyapunov_v1", ".lcm")).string();
  auto report = report_with_set_point({0.1, 0.2});
  report.citation = "Theorem 3, eq. 20";
  const auto current = encode(report);
  auto old = current;
  const std::uint64_t fingerprint = 0xc410b9cecb71a3a3ULL;  // version 1's, big-endian first
  for (int i = 0; i < 8; ++i)
    old[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(fingerprint >> (56 - 8 * i));
  ASSERT_NE(old, current);
  {
    lcm::LogFile log(path, "w");
    ASSERT_TRUE(log.good());
    const auto state = encode(two_link_state(0.0, 0.0));
    for (int k = 0; k < 2; ++k) {
      const auto& bytes = k == 0 ? state : old;
      lcm::LogEvent ev{};
      ev.eventnum = k;
      ev.timestamp = 1000 + k;
      ev.channel = k == 0 ? "arm1/ARM_STATE" : "arm1/LYAPUNOV";
      ev.datalen = static_cast<std::int32_t>(bytes.size());
      ev.data = const_cast<std::uint8_t*>(bytes.data());
      ASSERT_EQ(log.writeEvent(&ev), 0);
    }
  }
  const arm::viewer::LogIndex index(path, "");
  const auto last = index.last_of("LYAPUNOV", index.entries().size());
  ASSERT_TRUE(last.has_value());
  const auto bytes = index.payload(*last);
  EXPECT_EQ(bytes, current);
  arm_msgs::lyapunov_report_t l{};
  ASSERT_EQ(l.decode(bytes.data(), 0, static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));
  EXPECT_EQ(arm::viewer::lyapunov_json(l)["citation"], "Theorem 3, eq. 20");
  std::filesystem::remove(path);
}

// A log of arm_state_t version 1 (before the contacts were appended: the same bytes without the
// final num_contacts, under another fingerprint) replays as the current version with no
// contacts: the index's payload is the current encoding of the same state.
TEST(ViewerLogIndex, AVersion1StateReplaysAsTheCurrentVersionWithoutContacts) {
  const std::string path =
      (arm::test::unique_temp_path("viewer_log_index_state_v1", ".lcm")).string();
  auto state = two_link_state(0.5, 0.25);
  state.num_contacts = 0;
  const auto current = encode(state);
  std::vector<std::uint8_t> old(current.begin(), current.end() - 4);
  const std::uint64_t fingerprint = 0xab5886543cbc681aULL;  // version 1's, big-endian first
  for (int i = 0; i < 8; ++i)
    old[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(fingerprint >> (56 - 8 * i));
  {
    lcm::LogFile log(path, "w");
    ASSERT_TRUE(log.good());
    lcm::LogEvent ev{};
    ev.eventnum = 0;
    ev.timestamp = 1000;
    ev.channel = "arm1/ARM_STATE";
    ev.datalen = static_cast<std::int32_t>(old.size());
    ev.data = old.data();
    ASSERT_EQ(log.writeEvent(&ev), 0);
  }
  const arm::viewer::LogIndex index(path, "");
  const auto last = index.last_of("ARM_STATE", index.entries().size());
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(index.payload(*last), current);
  std::filesystem::remove(path);
}

}  // namespace
