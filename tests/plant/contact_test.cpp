// The plant's contact (plant.contact): links against a scenario's obstacles and against each
// other, as unilateral velocity rows of the plant's joint-space solve (plant/README.md,
// "Contact"). In-process, the plant library alone.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "../model/test_support.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/kinematics.hpp"
#include "arm/plant/plant.hpp"

namespace arm::plant {
namespace {

using model::testing::load_shipped;

// The rigid arm of eq. 15 (no motors, friction, saturation or stops) with contact on.
PlantOptions rigid_with_contact() {
  PlantOptions o;
  o.motors = false;
  o.friction = false;
  o.saturation = false;
  o.joint_limits = false;
  o.contact.enabled = true;
  return o;
}

// A wall beside the planar 2-link arm: the box y in [0.35, 0.45] m, z in [0, 0.6] m. The arm
// hangs from joint 1 at z = 0.6 m and swings towards +y with q1 > 0; straight (q2 = 0), link 2's
// far corner meets the wall's face y = 0.35 m at q1 = 0.667 rad.
ContactObstacle wall() {
  ContactObstacle w;
  w.id = 7;
  w.name = "wall";
  w.shape.kind = model::Shape::Kind::kBox;
  w.shape.size = Eigen::Vector3d(0.4, 0.1, 0.6);
  w.shape.origin = Eigen::Isometry3d::Identity();
  w.shape.origin.translation() = Eigen::Vector3d(0.0, 0.40, 0.30);
  return w;
}
constexpr double kWallAngle = 0.667;  // [rad] q1 at which the straight arm touches the wall

struct WallRun {
  Eigen::VectorXd q, qd;          // at the end
  double max_q1 = -1e9;           // [rad] over the run
  double max_y = -1e9;            // [m] farthest any corner of link 2's box got towards +y
  double max_depth = 0.0;         // [m] deepest overlap of any contact over the run
  std::vector<Contact> contacts;  // at the end
  Eigen::VectorXd law_torque;     // the law's torque at the end, gravity excluded [N m]
};

// Koditschek (1987)'s Theorem 3 law, eq. 20, written out: tau = k(q) + Kp (q_d - q) - Kd q',
// with the set point q_d = (1.2, 0) rad beyond the wall, from rest at q = 0, for 3 s.
WallRun drive_into_wall(const PlantOptions& options) {
  const auto robot = load_shipped("planar_2link");
  Plant plant(robot, options);
  plant.set_obstacles({wall()});
  plant.set_state(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  model::Data data(robot.model);
  const Eigen::Vector2d q_d(1.2, 0.0), kp(50.0, 20.0), kd(10.0, 2.0);
  WallRun run;
  Eigen::VectorXd tau(2);
  const int steps = static_cast<int>(std::lround(3.0 / plant.dt()));
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd q = plant.measurement().q, qd = plant.measurement().qd;
    run.law_torque = kp.cwiseProduct(q_d - q) - kd.cwiseProduct(qd);
    tau = model::gravity(robot.model, data, q) + run.law_torque;
    plant.step(Input{InputMode::kTorque, tau});
    run.max_q1 = std::max(run.max_q1, plant.truth().q[0]);
    const model::Shape& box = robot.model.bodies[1].collision.at(0);
    const Eigen::Isometry3d pose =
        model::forward_kinematics(robot.model, data, plant.truth().q)[1] * box.origin;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner(((c & 1) != 0 ? 0.5 : -0.5) * box.size.x(),
                                   ((c & 2) != 0 ? 0.5 : -0.5) * box.size.y(),
                                   ((c & 4) != 0 ? 0.5 : -0.5) * box.size.z());
      run.max_y = std::max(run.max_y, (pose * corner).y());
    }
    for (const Contact& c : plant.contacts()) run.max_depth = std::max(run.max_depth, c.depth);
  }
  run.q = plant.truth().q;
  run.qd = plant.truth().qd;
  run.contacts = plant.contacts();
  return run;
}

// The arm is stopped by the wall and rests against it (bent: the wall holds link 2's end and
// joint 2's weaker PD gives way, so q1 ends past the straight arm's touching angle). Tolerances:
//   - no corner of link 2's box ever passes the wall's face y = 0.35 m by more than the depth
//     bound below (the corners from the model's kinematics, independently of Bullet), and one
//     comes within 1 mm of it (it does reach the wall);
//   - the deepest overlap over the run, including the impact at about 1 m/s, is at most the
//     slop (1e-4 m, never corrected, by design) plus 1e-4 m: the speculative row ends each
//     step on the surface to first order, and what is left is the arc's curvature over one
//     step ((1 m/s x 1 ms)^2 / 0.54 m = 2e-6 m) and GJK/EPA's tolerance;
//   - at rest (|q'| < 1e-3 rad/s after 3 s: the law's damping settles it in about 0.5 s) the
//     contact forces hold the law's torque: sum J^T f = -(Kp (q_d - q) - Kd q') within 1 % (the
//     solver stops at a 1e-13 m/s residual; the rest is the velocity cap of the last step).
TEST(Contact, ALawDrivenIntoAWallStopsAtItAndRestsOnIt) {
  PlantOptions o = rigid_with_contact();
  const WallRun run = drive_into_wall(o);
  std::printf(
      "wall: link 2 reached y = %.7f m (face at 0.35), deepest overlap %.3g m, end q "
      "(%.6f, %.6f), %zu contacts\n",
      run.max_y, run.max_depth, run.q[0], run.q[1], run.contacts.size());
  EXPECT_LT(run.max_y, 0.35 + o.contact.slop + 1e-4);
  EXPECT_GT(run.max_y, 0.35 - 1e-3) << "it reaches the wall";
  EXPECT_GT(run.q[0], kWallAngle - 0.05) << "it rests at the wall, not short of it";
  EXPECT_LT(run.max_depth, o.contact.slop + 1e-4);
  EXPECT_LT(run.qd.cwiseAbs().maxCoeff(), 1e-3);
  ASSERT_FALSE(run.contacts.empty());
  const auto robot = load_shipped("planar_2link");
  model::Data data(robot.model);
  model::forward_kinematics(robot.model, data, run.q);
  Eigen::VectorXd held = Eigen::VectorXd::Zero(2);
  Eigen::MatrixXd jac(3, 2);
  for (const Contact& c : run.contacts) {
    EXPECT_EQ(c.other, Contact::Other::kObstacle);
    EXPECT_EQ(c.other_index, 7);
    EXPECT_EQ(c.link, 1) << "link 2's far end touches";
    // 1e-3: GJK's normal of a corner on a face is the face's to round-off, EPA's (overlap) to
    // its 1e-4 accuracy.
    EXPECT_NEAR(c.normal.y(), -1.0, 1e-3) << "the wall's face pushes towards -y";
    EXPECT_GE(c.normal_force, 0.0);
    model::point_jacobian(
        robot.model, data, c.link,
        data.world_T_body[static_cast<std::size_t>(c.link)].inverse() * c.position, jac);
    held += jac.transpose() * c.force;
  }
  const Eigen::VectorXd want = -run.law_torque;
  EXPECT_LT((held - want).norm(), 0.01 * want.norm())
      << held.transpose() << " vs " << want.transpose();
}

// Contact off: the same law passes through the wall to its set point (so the test above can
// fail: without the rows nothing stops the arm). Tolerance: within 0.02 rad of q_d = 1.2 rad
// after 3 s (the law settles in about 1 s; the straight arm's static error is 0).
TEST(Contact, OffTheArmPassesThroughTheWall) {
  PlantOptions o = rigid_with_contact();
  o.contact.enabled = false;
  const WallRun run = drive_into_wall(o);
  EXPECT_NEAR(run.q[0], 1.2, 0.02);
  EXPECT_GT(run.max_y, 0.45) << "link 2 went through the wall's 0.1 m";
  EXPECT_TRUE(run.contacts.empty());
}

// The same wall under the other integrator and with the motor layer (rigid gears, the rotors'
// N^2 J_m seen through the transmission rows): the contact rows are solved with the
// transmissions and friction in the same solve, so the arm stops at the wall alike. Tolerances
// as in the test above.
TEST(Contact, TheWallStopsTheArmUnderRk4AndWithMotors) {
  for (const bool rk4 : {false, true}) {
    for (const bool motors : {false, true}) {
      PlantOptions o = rigid_with_contact();
      o.integrator = rk4 ? Integrator::kRk4 : Integrator::kSemiImplicitEuler;
      o.motors = motors;
      o.inductance = false;
      o.flexible = false;
      o.friction = motors;  // the robot file's joint friction rows with the contact rows
      const WallRun run = drive_into_wall(o);
      SCOPED_TRACE(std::string(rk4 ? "rk4" : "semi-implicit Euler") + (motors ? ", motors" : ""));
      std::printf("wall (%s%s): link 2 reached y = %.7f m, deepest overlap %.3g m\n",
                  rk4 ? "rk4" : "euler", motors ? ", motors" : "", run.max_y, run.max_depth);
      EXPECT_LT(run.max_y, 0.35 + o.contact.slop + 1e-4);
      EXPECT_GT(run.q[0], kWallAngle - 0.05);
      EXPECT_LT(run.max_depth, o.contact.slop + 1e-4);
      EXPECT_FALSE(run.contacts.empty());
    }
  }
}

// A plastic impact (no restitution, frictionless wall, no gravity, no torque): the contact
// removes the kinetic energy of the normal motion in the arm's inertia,
//   dE = (J_n v)^2 / (2 J_n M(q)^-1 J_n^T)
// (the normal impulse p = -(J_n v) / (J_n M^-1 J_n^T) that stops the contact point; E. T.
// Whittaker, "A Treatise on the Analytical Dynamics of Particles and Rigid Bodies", sec. 7.1 on
// impulsive motion; Stewart and Trinkle's time stepping is inelastic), with M, J_n and v at the
// step before the impact. The impact takes two steps (the speculative row lets the point reach
// the surface, the next one stops it); over them the configuration moves by 2 h |q'| = 4e-4 rad
// at dt = 0.1 ms, so M and J_n change by about 1e-3 relative: 0.2 % tolerance. The free motion
// conserves the energy before the impact to far better (semi-implicit Euler at omega h ~ 1e-3).
TEST(Contact, AnInelasticImpactRemovesTheNormalKineticEnergyTheModelPredicts) {
  const auto robot = load_shipped("planar_2link");
  PlantOptions o = rigid_with_contact();
  o.gravity = false;
  o.dt = 1e-4;
  o.contact.friction = 0.0;
  Plant plant(robot, o);
  plant.set_obstacles({wall()});
  plant.set_state(Eigen::Vector2d(0.3, 0.0), Eigen::Vector2d(2.0, 0.0));
  model::Data data(robot.model);
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  Eigen::VectorXd q0, v0;
  int k = 0;
  for (; k < 20000; ++k) {
    q0 = plant.truth().q;
    v0 = plant.truth().qd;
    plant.step(Input{InputMode::kTorque, zero});
    if (!plant.contacts().empty()) break;
  }
  ASSERT_LT(k, 20000) << "the arm never reached the wall";
  const Contact first = plant.contacts().front();
  const double e_before = model::kinetic_energy(robot.model, data, q0, v0);
  plant.step(Input{InputMode::kTorque, zero});
  const double e_after =
      model::kinetic_energy(robot.model, data, plant.truth().q, plant.truth().qd);
  // The model's prediction at (q0, v0).
  model::forward_kinematics(robot.model, data, q0);
  Eigen::MatrixXd jac(3, 2);
  model::point_jacobian(
      robot.model, data, first.link,
      data.world_T_body[static_cast<std::size_t>(first.link)].inverse() * first.position, jac);
  const Eigen::RowVector2d jn = first.normal.transpose() * jac;
  const Eigen::MatrixXd m = model::mass_matrix(robot.model, data, q0);
  const double inverse_mass = (jn * m.llt().solve(jn.transpose()))(0, 0);
  const double vn = (jn * v0).value();
  const double predicted = vn * vn / (2.0 * inverse_mass);
  const double lost = e_before - e_after;
  std::printf(
      "impact at step %d: v_n %.4f m/s, kinetic energy %.6f -> %.6f J, lost %.6f J, "
      "predicted %.6f J (%.3g relative)\n",
      k, vn, e_before, e_after, lost, predicted, (lost - predicted) / predicted);
  ASSERT_LT(vn, -0.1) << "the point approaches the wall";
  EXPECT_LT(e_after, e_before - 0.05 * e_before) << "a real part of the energy is lost";
  EXPECT_NEAR(lost, predicted, 2e-3 * predicted);
  // After the impact the point no longer approaches the wall (1 % of its speed before).
  model::forward_kinematics(robot.model, data, plant.truth().q);
  EXPECT_GT((jn * plant.truth().qd).value(), 0.01 * vn);
}

// Three links in a plane (joint axes along x, no gravity): joint 3 driven to fold link 3 back
// along link 1 (q3 = pi) is stopped when link 3 meets link 1, a non-adjacent pair; contact off,
// it folds through. The links are 4 cm thick boxes, link 3 0.3 m long on a 0.1 m link 2: link
// 3's side meets link 1's lower corner, (y, z) = (0.02, 0.1) m from joint 3, where that corner is
// link 3's half width from its axis: 0.02 cos q3 + 0.1 sin q3 = 0.02, q3 = 2.7468 rad.
model::RobotDescription folding_arm() {
  const std::string urdf = R"(<robot name="fold3">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.2" upper="3.2" effort="100" velocity="10"/></joint>
  <link name="l1"><inertial><origin xyz="0 0 -0.15"/><mass value="1"/>
      <inertia ixx="0.0075" iyy="0.0075" izz="0.0003" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.15"/><geometry><box size="0.04 0.04 0.3"/></geometry></collision></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 -0.3"/><axis xyz="1 0 0"/><limit lower="-3.2" upper="3.2" effort="100" velocity="10"/></joint>
  <link name="l2"><inertial><origin xyz="0 0 -0.05"/><mass value="0.5"/>
      <inertia ixx="0.0005" iyy="0.0005" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.05"/><geometry><box size="0.04 0.04 0.1"/></geometry></collision></link>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0 -0.1"/><axis xyz="1 0 0"/><limit lower="-3.2" upper="3.2" effort="100" velocity="10"/></joint>
  <link name="l3"><inertial><origin xyz="0 0 -0.15"/><mass value="1"/>
      <inertia ixx="0.0075" iyy="0.0075" izz="0.0003" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.15"/><geometry><box size="0.04 0.04 0.3"/></geometry></collision></link>
</robot>)";
  model::RobotDescription r;
  r.model = model::load_urdf_string(urdf, "l3", "fold3 (contact_test)");
  for (const model::Body& b : r.model.bodies) {
    model::ActuatorSpec a;
    a.joint = b.joint.name;
    r.actuators.push_back(a);
  }
  r.actuators_assumed = true;
  return r;
}

struct FoldRun {
  double q3 = 0.0;
  std::vector<Contact> contacts;
  double max_depth = 0.0;
};

FoldRun fold(bool contact) {
  const model::RobotDescription robot = folding_arm();
  PlantOptions o = rigid_with_contact();
  o.gravity = false;
  o.contact.enabled = contact;
  Plant plant(robot, o);
  plant.set_state(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d q_d(0.0, 0.0, std::numbers::pi), kp(20.0, 20.0, 5.0), kd(2.0, 2.0, 0.5);
  FoldRun run;
  for (int k = 0; k < 4000; ++k) {
    const Eigen::VectorXd q = plant.measurement().q, qd = plant.measurement().qd;
    plant.step(Input{InputMode::kTorque, kp.cwiseProduct(q_d - q) - kd.cwiseProduct(qd)});
    for (const Contact& c : plant.contacts()) run.max_depth = std::max(run.max_depth, c.depth);
  }
  run.q3 = plant.truth().q[2];
  run.contacts = plant.contacts();
  return run;
}

// Tolerances: stopped within 0.005 rad of the touching angle (the contact force bends joints 1
// and 2 against their PD, 20 N m/rad, by about 1e-3 rad); off, within 0.01 rad of pi after 4 s
// (the PD settles in about 1.5 s). The overlap bound is the wall test's, for the same reasons.
TEST(Contact, SelfCollisionStopsALinkFoldedOntoANonAdjacentOne) {
  const FoldRun on = fold(true);
  const FoldRun off = fold(false);
  std::printf("fold: q3 %.6f rad with contact (%zu contacts, deepest %.3g m), %.6f without\n",
              on.q3, on.contacts.size(), on.max_depth, off.q3);
  EXPECT_NEAR(on.q3, 2.7468, 0.005);
  EXPECT_NEAR(off.q3, std::numbers::pi, 0.01);
  ASSERT_FALSE(on.contacts.empty());
  for (const Contact& c : on.contacts) {
    EXPECT_EQ(c.other, Contact::Other::kLink);
    const bool l1_l3 = (c.link == 0 && c.other_index == 2) || (c.link == 2 && c.other_index == 0);
    EXPECT_TRUE(l1_l3) << "link " << c.link << " on link " << c.other_index;
  }
  EXPECT_LT(on.max_depth, PlantOptions{}.contact.slop + 1e-4);
  const Plant plant(folding_arm(), rigid_with_contact());
  const auto excluded = plant.excluded_contact_pairs();
  ASSERT_EQ(excluded.size(), 3U) << "the three parent-child pairs only";
  EXPECT_EQ(excluded[0], "base-l1 (adjacent)");
}

// Without a contact the rows never exist, and the step is the one without contact to the bit:
// the Panda under the flagship's first law (eq. 20 from the flagship's start to its first set
// point, 2 s) with contact on and off, both q and q' compared bit for bit at every step. Its
// links pass each other closely (within the contact distance at times) without touching.
TEST(Contact, ARunWithoutContactsIsBitIdenticalWithContactOnAndOff) {
  const auto robot = load_shipped("panda");
  model::Data data(robot.model);
  PlantOptions on;
  on.motors = false;
  on.friction = false;
  PlantOptions off = on;
  off.contact.enabled = false;
  Plant a(robot, on), b(robot, off);
  Eigen::VectorXd q0(7), q_d(7), kp(7), kd(7);
  q0 << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  q_d << 0.3, -0.5, 0.2, -2.0, 0.1, 1.8, 0.9;
  kp << 100, 100, 100, 100, 20, 20, 10;
  kd << 20, 20, 20, 20, 3, 3, 1;
  a.set_state(q0, Eigen::VectorXd::Zero(7));
  b.set_state(q0, Eigen::VectorXd::Zero(7));
  for (int k = 0; k < 2000; ++k) {
    const Eigen::VectorXd q = a.measurement().q, qd = a.measurement().qd;
    const Eigen::VectorXd tau =
        model::gravity(robot.model, data, q) + kp.cwiseProduct(q_d - q) - kd.cwiseProduct(qd);
    a.step(Input{InputMode::kTorque, tau});
    b.step(Input{InputMode::kTorque, tau});
    ASSERT_TRUE(a.contacts().empty()) << "step " << k;
    ASSERT_EQ(std::memcmp(a.truth().q.data(), b.truth().q.data(), 7 * sizeof(double)), 0)
        << "step " << k;
    ASSERT_EQ(std::memcmp(a.truth().qd.data(), b.truth().qd.data(), 7 * sizeof(double)), 0)
        << "step " << k;
  }
}

class ContactFile : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    const auto path = std::filesystem::temp_directory_path() /
                      (std::string("plant_contact_") +
                       ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml");
    std::ofstream(path) << text;
    return path.string();
  }
  static std::string error(const std::string& file) {
    try {
      (void)load_plant_options(file, "plant");
    } catch (const PlantError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(ContactFile, ReadsTheSwitchAndTheMappingWithDefaultsOn) {
  EXPECT_TRUE(load_plant_options(write("plant:\n  dt: 0.001\n"), "plant").contact.enabled);
  EXPECT_FALSE(load_plant_options(write("plant:\n  contact: false\n"), "plant").contact.enabled);
  const ContactOptions c =
      load_plant_options(write("plant:\n  contact: {friction: 0.8, slop: 2.0e-4, distance: 0.01, "
                               "recovery: 0.1, self_collision: false}\n"),
                         "plant")
          .contact;
  EXPECT_TRUE(c.enabled);
  EXPECT_FALSE(c.self_collision);
  EXPECT_DOUBLE_EQ(c.friction, 0.8);
  EXPECT_DOUBLE_EQ(c.slop, 2.0e-4);
  EXPECT_DOUBLE_EQ(c.distance, 0.01);
  EXPECT_DOUBLE_EQ(c.recovery, 0.1);
}

// Every bad value names the file and the key, and says what is allowed.
TEST_F(ContactFile, RefusesBadInputNamingFileAndKey) {
  const auto word = write("plant:\n  contact: maybe\n");
  EXPECT_NE(error(word).find("plant.contact"), std::string::npos) << error(word);
  EXPECT_NE(error(word).find("true or false"), std::string::npos) << error(word);
  EXPECT_NE(error(word).find(word), std::string::npos) << error(word);
  const auto list = write("plant:\n  contact: [1, 2]\n");
  EXPECT_NE(error(list).find("plant.contact"), std::string::npos) << error(list);
  EXPECT_NE(error(list).find("mapping"), std::string::npos) << error(list);
  const auto unknown = write("plant:\n  contact: {frictoin: 0.3}\n");
  EXPECT_NE(error(unknown).find("plant.contact.frictoin"), std::string::npos) << error(unknown);
  const auto negative = write("plant:\n  contact: {friction: -0.1}\n");
  EXPECT_NE(error(negative).find("plant.contact.friction"), std::string::npos) << error(negative);
  const auto slop = write("plant:\n  contact: {slop: 0.01, distance: 0.005}\n");
  EXPECT_NE(error(slop).find("plant.contact.slop"), std::string::npos) << error(slop);
  const auto recovery = write("plant:\n  contact: {recovery: 2}\n");
  EXPECT_NE(error(recovery).find("plant.contact.recovery"), std::string::npos) << error(recovery);
  const auto distance = write("plant:\n  contact: {distance: 0}\n");
  EXPECT_NE(error(distance).find("plant.contact.distance"), std::string::npos) << error(distance);
}

// Obstacles that change between steps (what the plant node does when a task objective brings
// new ones): the PD law of the wall tests drives the arm from rest towards q_d = (1.2, 0) rad
// with no obstacle; 0.1 s in (q1 about 0.2 rad, moving towards the wall at 2 rad/s) the wall
// is set, and it stops the arm as if it had been there from the start; at 2 s the wall is
// removed and the arm goes on to q_d. Tolerances: while the wall stands, the bounds of the
// test above (no corner of link 2 past the face by more than slop + 1e-4 m); at 5 s within
// 0.02 rad of q_d (as when contact is off: the law settles in about 1 s); setting the same list
// again reports no change.
TEST(Contact, AnObstacleSetMidRunStopsTheArmAndItsRemovalLetsItThrough) {
  const auto robot = load_shipped("planar_2link");
  const PlantOptions o = rigid_with_contact();
  Plant plant(robot, o);
  plant.set_state(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  model::Data data(robot.model);
  const Eigen::Vector2d q_d(1.2, 0.0), kp(50.0, 20.0), kd(10.0, 2.0);
  auto step = [&] {
    const Eigen::VectorXd q = plant.measurement().q, qd = plant.measurement().qd;
    const Eigen::VectorXd tau =
        model::gravity(robot.model, data, q) + kp.cwiseProduct(q_d - q) - kd.cwiseProduct(qd);
    plant.step(Input{InputMode::kTorque, tau});
  };
  auto link2_max_y = [&] {
    const model::Shape& box = robot.model.bodies[1].collision.at(0);
    const Eigen::Isometry3d pose =
        model::forward_kinematics(robot.model, data, plant.truth().q)[1] * box.origin;
    double y = -1e9;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner(((c & 1) != 0 ? 0.5 : -0.5) * box.size.x(),
                                   ((c & 2) != 0 ? 0.5 : -0.5) * box.size.y(),
                                   ((c & 4) != 0 ? 0.5 : -0.5) * box.size.z());
      y = std::max(y, (pose * corner).y());
    }
    return y;
  };
  for (int k = 0; k < 100; ++k) step();
  EXPECT_TRUE(plant.contacts().empty());
  ASSERT_GT(plant.truth().qd[0], 1.0) << "moving freely towards the wall's place";
  ASSERT_LT(link2_max_y(), 0.35 - 0.05) << "still well short of the wall's face";
  EXPECT_TRUE(plant.set_obstacles({wall()}));
  EXPECT_FALSE(plant.set_obstacles({wall()})) << "the same list again is no change";
  double max_y = -1e9;
  bool touched = false;
  for (int k = 100; k < 2000; ++k) {
    step();
    max_y = std::max(max_y, link2_max_y());
    for (const Contact& c : plant.contacts()) touched = touched || c.other_index == 7;
  }
  std::printf("wall set at 0.1 s: link 2 reached y = %.7f m (face at 0.35), q1 %.6f at 2 s\n",
              max_y, plant.truth().q[0]);
  EXPECT_TRUE(touched) << "the wall's contacts are reported";
  EXPECT_LT(max_y, 0.35 + o.contact.slop + 1e-4);
  EXPECT_GT(max_y, 0.35 - 1e-3) << "it reaches the wall";
  EXPECT_LT(plant.truth().q[0], 1.0) << "held at the wall (0.89 rad, bent), short of q_d";
  EXPECT_TRUE(plant.set_obstacles({}));
  for (int k = 2000; k < 5000; ++k) step();
  EXPECT_NEAR(plant.truth().q[0], 1.2, 0.02) << "through the wall's place once it is gone";
  EXPECT_GT(link2_max_y(), 0.45);
  EXPECT_TRUE(plant.contacts().empty());
}

TEST(Contact, AnObstacleWithoutASizeIsRefusedNamingIt) {
  Plant plant(load_shipped("planar_2link"), rigid_with_contact());
  ContactObstacle w = wall();
  w.shape.size.y() = 0.0;
  try {
    plant.set_obstacles({w});
    FAIL() << "accepted";
  } catch (const PlantError& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle 7 'wall'"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(plant.obstacles().empty()) << "nothing changed";
}

}  // namespace
}  // namespace arm::plant
