// URDF, DH and robot-file loading: what is built, and what bad input is told.
#include "arm/model/loaders.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <random>

#include "arm/model/dynamics.hpp"
#include "arm/model/kinematics.hpp"
#include "test_support.hpp"

namespace arm::model {
namespace {

using testing::load_shipped;
using testing::random_configuration;
using testing::random_vector;
using testing::relative_error;

// Two revolute links; link2 carries a fixed, massive "tool" link.
constexpr const char* kTwoLinkWithTool = R"(<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="2" effort="10"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.2 0 0"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
    <collision><geometry><box size="0.4 0.05 0.05"/></geometry></collision>
  </link>
  <joint name="j2" type="continuous">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="0 0 2"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>
  <joint name="fix" type="fixed">
    <parent link="l2"/><child link="tool"/><origin xyz="0.3 0 0"/>
  </joint>
  <link name="tool">
    <inertial><mass value="0.25"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
    <collision><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
</robot>)";

TEST(UrdfLoader, MergesFixedLinksIntoTheirBodyAndKeepsTheirFrames) {
  const Model m = load_urdf_string(kTwoLinkWithTool, "tool", "inline");
  ASSERT_EQ(m.dof(), 2);
  EXPECT_EQ(m.bodies[1].joint.name, "j2");
  EXPECT_TRUE(std::isinf(m.bodies[1].joint.upper));  // continuous: no position limit
  EXPECT_DOUBLE_EQ(m.bodies[1].joint.axis.norm(), 1.0);
  const Inertial& l2 = m.bodies[1].inertial;
  EXPECT_DOUBLE_EQ(l2.mass, 0.75);
  // COM of 0.5 kg at x = 0.1 and 0.25 kg at x = 0.3.
  EXPECT_NEAR(l2.com.x(), (0.5 * 0.1 + 0.25 * 0.3) / 0.75, 1e-15);
  EXPECT_EQ(m.bodies[1].collision.size(), 1u);
  EXPECT_NEAR(m.bodies[1].collision[0].origin.translation().x(), 0.3, 1e-15);
  Data data(m);
  const Eigen::Isometry3d ee = end_effector_pose(m, data, Eigen::Vector2d(0.0, M_PI / 2));
  EXPECT_NEAR(ee.translation().x(), 0.4, 1e-15);
  EXPECT_NEAR(ee.translation().y(), 0.3, 1e-15);
  EXPECT_NEAR(ee.translation().z(), 0.1, 1e-15);
}

TEST(UrdfLoader, RefusesMalformedXmlNamingTheSource) {
  try {
    (void)load_urdf_string("<robot name='x'><link name='a'>", "", "broken.urdf");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.urdf"), std::string::npos) << e.what();
  }
}

TEST(UrdfLoader, RefusesFloatingJointsAndUnknownEndEffector) {
  std::string floating = kTwoLinkWithTool;
  floating.replace(floating.find("type=\"continuous\""), 17, "type=\"floating\"");
  EXPECT_THROW((void)load_urdf_string(floating, "", "f"), ModelError);
  try {
    (void)load_urdf_string(kTwoLinkWithTool, "gripper", "inline");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("gripper"), std::string::npos) << e.what();
  }
}

TEST(UrdfLoader, RefusesNegativeMass) {
  std::string bad = kTwoLinkWithTool;
  bad.replace(bad.find("<mass value=\"0.5\"/>"), 19, "<mass value=\"-0.5\"/>");
  EXPECT_THROW((void)load_urdf_string(bad, "", "neg"), ModelError);
}

// The loader's error for a URDF, "" if it loads.
std::string urdf_error(const std::string& xml) {
  try {
    (void)load_urdf_string(xml, "", "hostile.urdf");
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// A joint whose child is an ancestor: urdfdom links the loop into its graph (each link's parent
// is the last joint naming it), and a walk of it never ended (the tools died of the recursion).
TEST(UrdfLoader, RefusesAKinematicLoopNamingTheFileAndTheJoint) {
  const std::string loop = replaced(kTwoLinkWithTool, "</robot>",
                                    R"(<joint name="back" type="revolute">
    <parent link="l2"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="2" effort="10"/></joint></robot>)");
  const std::string e = urdf_error(loop);
  EXPECT_NE(e.find("hostile.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("loop"), std::string::npos) << e;
  // urdfdom's graph reaches l1 through 'back' (its last parent), so either joint of the loop
  // may be the one reported; both name the loop's link.
  EXPECT_TRUE(e.find("joint 'back'") != std::string::npos ||
              e.find("joint 'j1'") != std::string::npos)
      << e;
  // A link that is the child of two joints (not a loop, but not a tree either) as well.
  const std::string two_parents = replaced(kTwoLinkWithTool, "</robot>",
                                           R"(<joint name="again" type="fixed">
    <parent link="base"/><child link="tool"/></joint></robot>)");
  EXPECT_NE(urdf_error(two_parents).find("'tool'"), std::string::npos) << urdf_error(two_parents);
}

// urdfdom logs an inertial value it cannot read and goes on with mass and inertia zero; the
// loader refuses it, naming the file, the link and the attribute.
TEST(UrdfLoader, RefusesUnparsableOrNonFiniteInertialValuesNamingLinkAndAttribute) {
  const std::string mass = "<mass value=\"0.5\"/>";
  for (const std::string value : {"heavy", "nan", "1e999", "inf", "", "0.5 0.5"}) {
    const std::string e =
        urdf_error(replaced(kTwoLinkWithTool, mass, "<mass value=\"" + value + "\"/>"));
    EXPECT_NE(e.find("hostile.urdf"), std::string::npos) << value << ": " << e;
    EXPECT_NE(e.find("link 'l2'"), std::string::npos) << value << ": " << e;
    EXPECT_NE(e.find("<mass> attribute 'value'"), std::string::npos) << value << ": " << e;
  }
  const std::string missing = urdf_error(replaced(kTwoLinkWithTool, mass, "<mass/>"));
  EXPECT_NE(missing.find("link 'l2': <inertial><mass> attribute 'value' is missing"),
            std::string::npos)
      << missing;
  const std::string ixx = urdf_error(replaced(kTwoLinkWithTool, "ixx=\"0.001\"", "ixx=\"abc\""));
  EXPECT_NE(ixx.find("link 'l2': <inertial><inertia> attribute 'ixx' is 'abc'"), std::string::npos)
      << ixx;
  const std::string origin = urdf_error(
      replaced(kTwoLinkWithTool, "<origin xyz=\"0.1 0 0\"/>", "<origin xyz=\"0.1 nan 0\"/>"));
  EXPECT_NE(origin.find("link 'l2': <inertial><origin> attribute 'xyz'"), std::string::npos)
      << origin;
  EXPECT_EQ(urdf_error(kTwoLinkWithTool), "");  // the unchanged document loads
}

// The limits every tool must agree on: a negative effort was dropped to "no limit" by the
// loader (arm-model accepted it); an inertia without I1 + I2 >= I3 passed arm-model and was
// refused by arm-plant's Bullet multibody without naming file or body.
TEST(UrdfLoader, RefusesNegativeEffortAndInertiaBreakingTheTriangleInequality) {
  const std::string effort =
      urdf_error(replaced(kTwoLinkWithTool, "effort=\"10\"", "effort=\"-10\""));
  EXPECT_NE(effort.find("hostile.urdf: joint 'j1': <limit> attribute 'effort' is -10"),
            std::string::npos)
      << effort;
  // (0.001, 0.002, 0.004): 0.001 + 0.002 < 0.004, all moments positive.
  const std::string triangle =
      urdf_error(replaced(kTwoLinkWithTool, "iyy=\"0.002\" iyz=\"0\" izz=\"0.002\"",
                          "iyy=\"0.002\" iyz=\"0\" izz=\"0.004\""));
  EXPECT_NE(triangle.find("hostile.urdf"), std::string::npos) << triangle;
  EXPECT_NE(triangle.find("body 'l2'"), std::string::npos) << triangle;
  EXPECT_NE(triangle.find("triangle inequality"), std::string::npos) << triangle;
  // On the edge (a thin rod, 0.002 + 0.002 = 0.004 exactly) it loads: the tolerance is only
  // round-off.
  EXPECT_EQ(urdf_error(replaced(
                kTwoLinkWithTool,
                "ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.002\" iyz=\"0\" izz=\"0.002\"",
                "ixx=\"0.004\" ixy=\"0\" ixz=\"0\" iyy=\"0.002\" iyz=\"0\" izz=\"0.002\"")),
            "");
}

// Koditschek (1987)'s joint transformation (3.1.2), written out as a 4 x 4 matrix. The scan prints
// the third column as (-sin a sin t, sin a cos t, cos a), which is not orthogonal to the second
// column; the standard DH matrix (and the only rotation of this form) has (sin a sin t,
// -sin a cos t, cos a), used here.
Eigen::Matrix4d koditschek_dh_matrix(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha),
               sa = std::sin(alpha);
  Eigen::Matrix4d f;
  f << ct, -ca * st, sa * st, a * ct,  //
      st, ca * ct, -sa * ct, a * st,   //
      0, sa, ca, d,                    //
      0, 0, 0, 1;
  return f;
}

const std::filesystem::path kPumaDh =
    std::filesystem::path(ARM_SHARE_DIR) / "robots" / "puma560_dh.yaml";

TEST(DhLoader, FramesEqualTheProductOfKoditscheksJointMatrices) {
  const Model m = load_dh_file(kPumaDh);
  const YAML::Node rows = YAML::LoadFile(kPumaDh.string())["joints"];
  ASSERT_EQ(static_cast<int>(rows.size()), m.dof());
  Data data(m);
  std::mt19937 rng(5);
  for (int s = 0; s < 20; ++s) {
    const Eigen::VectorXd q = random_configuration(m, rng);
    Eigen::Matrix4d product = Eigen::Matrix4d::Identity();
    for (int i = 0; i < m.dof(); ++i) {
      const YAML::Node r = rows[i];
      product *= koditschek_dh_matrix(r["theta"].as<double>() + q[i], r["d"].as<double>(),
                                      r["a"].as<double>(), r["alpha"].as<double>());
      const Eigen::Isometry3d frame =
          frame_pose(m, data, q, m.frame_index("dh_frame" + std::to_string(i + 1)));
      // A product of at most 6 exact rotations: round-off only.
      EXPECT_LT((frame.matrix() - product).norm(), 1e-13) << "frame " << i + 1;
    }
    EXPECT_LT((end_effector_pose(m, data, q).matrix() - product).norm(), 1e-13);
  }
}

// The shipped PUMA comes both as a DH table and as a URDF generated from it: the two loaders
// must build the same arm (positions, Jacobian, inertia, inverse dynamics).
TEST(DhLoader, Puma560TableAndUrdfDescribeTheSameArm) {
  const Model dh = load_dh_file(kPumaDh);
  const Model urdf = load_shipped("puma560").model;
  ASSERT_EQ(dh.dof(), urdf.dof());
  Data a(dh), b(urdf);
  std::mt19937 rng(6);
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd q = random_configuration(urdf, rng);
    const Eigen::VectorXd qd = random_vector(urdf.dof(), 2.0, rng);
    const Eigen::VectorXd qdd = random_vector(urdf.dof(), 5.0, rng);
    EXPECT_LT(
        (end_effector_pose(dh, a, q).matrix() - end_effector_pose(urdf, b, q).matrix()).norm(),
        1e-9);
    EXPECT_LT(relative_error(mass_matrix(dh, a, q), mass_matrix(urdf, b, q)), 1e-9);
    EXPECT_LT(
        relative_error(inverse_dynamics(dh, a, q, qd, qdd), inverse_dynamics(urdf, b, q, qd, qdd)),
        1e-9);
  }
}

class RobotFileInTempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("arm_model_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  std::string error_of(const std::string& file) {
    try {
      (void)load_robot((dir_ / file).string(), {});
    } catch (const ModelError& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path dir_;
};

TEST_F(RobotFileInTempDir, ErrorsNameTheFileAndTheKey) {
  write("two.urdf", kTwoLinkWithTool);
  write("ok.yaml",
        "model: {urdf: two.urdf, end_effector: tool}\nactuators:\n  - {joint: j1}\n  - {joint: "
        "j2}\n");
  EXPECT_EQ(error_of("ok.yaml"), "");
  write(
      "bad_number.yaml",
      "model: {urdf: two.urdf}\nactuators:\n  - {joint: j1, gear_ratio: fast}\n  - {joint: j2}\n");
  const std::string e1 = error_of("bad_number.yaml");
  EXPECT_NE(e1.find("bad_number.yaml"), std::string::npos) << e1;
  EXPECT_NE(e1.find("actuators[0].gear_ratio"), std::string::npos) << e1;
  write("count.yaml", "model: {urdf: two.urdf}\nactuators:\n  - {joint: j1}\n");
  EXPECT_NE(error_of("count.yaml").find("2 joints"), std::string::npos) << error_of("count.yaml");
  write("joint.yaml", "model: {urdf: two.urdf}\nactuators:\n  - {joint: j1}\n  - {joint: elbow}\n");
  EXPECT_NE(error_of("joint.yaml").find("elbow"), std::string::npos);
  write("neg.yaml",
        "model: {urdf: two.urdf}\nactuators:\n  - {joint: j1, friction: {viscous: -1}}\n  - "
        "{joint: j2}\n");
  EXPECT_NE(error_of("neg.yaml").find("actuators[0].friction.viscous"), std::string::npos)
      << error_of("neg.yaml");
  write("unknown.yaml",
        "model: {urdf: two.urdf}\nactuators:\n  - {joint: j1, motor: {torque_constant: 1, "
        "back_emf_constant: 1, "
        "armature_resistance: 1, rotor_inertia: 1, armature_inductanse: 1}}\n  - {joint: j2}\n");
  EXPECT_NE(error_of("unknown.yaml").find("actuators[0].motor.armature_inductanse"),
            std::string::npos)
      << error_of("unknown.yaml");
  write("no_kt.yaml",
        "model: {urdf: two.urdf}\nactuators:\n  - {joint: j1, motor: {back_emf_constant: 1, "
        "armature_resistance: 1, rotor_inertia: 1}}\n  - {joint: j2}\n");
  EXPECT_NE(error_of("no_kt.yaml").find("actuators[0].motor.torque_constant' is missing"),
            std::string::npos)
      << error_of("no_kt.yaml");
  write("neg_k.yaml",
        "model: {urdf: two.urdf}\nactuators:\n  - {joint: j1, transmission: {stiffness: -5, "
        "damping: 1}}\n"
        "  - {joint: j2}\n");
  EXPECT_NE(error_of("neg_k.yaml").find("actuators[0].transmission.stiffness"), std::string::npos);
  for (const char* gear : {"-100", "0"}) {
    write("gear.yaml",
          std::string("model: {urdf: two.urdf}\nactuators:\n  - {joint: j1, gear_ratio: ") + gear +
              "}\n  - {joint: j2}\n");
    EXPECT_NE(error_of("gear.yaml").find("gear.yaml: key 'actuators[0].gear_ratio' must be > 0"),
              std::string::npos)
        << error_of("gear.yaml");
  }
  write("syntax.yaml", "model: {urdf: two.urdf\n");
  EXPECT_NE(error_of("syntax.yaml").find("syntax"), std::string::npos) << error_of("syntax.yaml");
  write("missing.yaml", "model: {urdf: nowhere.urdf}\n");
  EXPECT_NE(error_of("missing.yaml").find("nowhere.urdf"), std::string::npos);
  write("both.yaml", "model: {urdf: two.urdf, dh: x.yaml}\n");
  EXPECT_NE(error_of("both.yaml").find("exactly one"), std::string::npos);
}

// A bare URDF is a robot: the URDF's model and, per joint, the default actuator data (an ideal
// torque source: gear ratio 1, no motor, transmission or friction; torque limit = <limit
// effort>, none without a limit), marked assumed; the model is the robot-file route's, and a
// bad URDF keeps the URDF loader's errors. Exact: copies of the URDF's numbers.
TEST_F(RobotFileInTempDir, BareUrdfLoadsWithAssumedDefaultActuatorData) {
  write("two.urdf", kTwoLinkWithTool);
  const RobotDescription r = load_robot((dir_ / "two.urdf").string(), {});
  EXPECT_TRUE(r.actuators_assumed);
  EXPECT_EQ(r.file, dir_ / "two.urdf");
  EXPECT_EQ(r.description_file, dir_ / "two.urdf");
  ASSERT_EQ(r.actuators.size(), 2U);
  for (const ActuatorSpec& a : r.actuators) {
    EXPECT_EQ(a.gear_ratio, 1.0) << a.joint;
    EXPECT_FALSE(a.motor) << a.joint;
    EXPECT_FALSE(a.transmission) << a.joint;
    EXPECT_FALSE(a.friction) << a.joint;
    EXPECT_FALSE(a.limits.voltage || a.limits.current) << a.joint;
  }
  EXPECT_EQ(r.actuators[0].joint, "j1");
  ASSERT_TRUE(r.actuators[0].limits.torque);
  EXPECT_EQ(*r.actuators[0].limits.torque, 10.0);  // <limit effort="10">
  EXPECT_EQ(r.actuators[1].joint, "j2");
  EXPECT_FALSE(r.actuators[1].limits.torque);  // continuous, no <limit>

  write("two.yaml", "model: {urdf: two.urdf}\n");
  const RobotDescription y = load_robot((dir_ / "two.yaml").string(), {});
  EXPECT_FALSE(y.actuators_assumed);
  EXPECT_EQ(y.description_file, dir_ / "two.urdf");
  ASSERT_EQ(y.model.dof(), r.model.dof());
  EXPECT_EQ(y.model.name, r.model.name);
  for (int i = 0; i < r.model.dof(); ++i) {
    EXPECT_EQ(y.model.bodies[i].inertial.mass, r.model.bodies[i].inertial.mass);
  }

  write("broken.urdf", "<robot name=\"x\"><link name=\"a\">");
  const std::string broken = error_of("broken.urdf");
  EXPECT_NE(broken.find("broken.urdf: not a valid URDF"), std::string::npos) << broken;
  const std::string missing = error_of("nowhere.urdf");
  EXPECT_NE(missing.find("nowhere.urdf: cannot open URDF file"), std::string::npos) << missing;
}

TEST(RobotFile, UnknownRobotNameListsTheKnownOnes) {
  try {
    (void)load_robot("r2d2", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
    FAIL();
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("r2d2"), std::string::npos);
    EXPECT_NE(what.find("panda"), std::string::npos) << what;
  }
}

class EveryRobot : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryRobot, LoadsWithOneActuatorPerJointAndCollisionShapes) {
  const RobotDescription r = load_shipped(GetParam());
  ASSERT_EQ(static_cast<int>(r.actuators.size()), r.model.dof());
  for (int i = 0; i < r.model.dof(); ++i) {
    EXPECT_EQ(r.actuators[i].joint, r.model.bodies[i].joint.name);
    EXPECT_TRUE(std::isfinite(r.model.bodies[i].joint.lower)) << r.model.bodies[i].joint.name;
    EXPECT_GT(r.model.bodies[i].joint.effort_limit, 0.0);
  }
  std::size_t shapes = 0;
  for (const Body& b : r.model.bodies) shapes += b.collision.size();
  EXPECT_GT(shapes, 0u);
  EXPECT_FALSE(r.description.empty());
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, EveryRobot, ::testing::ValuesIn(testing::shipped_robots()),
                         testing::RobotName());

}  // namespace
}  // namespace arm::model
