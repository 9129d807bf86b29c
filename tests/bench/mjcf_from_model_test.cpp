// The MJCF model written for the plant benchmark (bench/mjcf_from_model.cpp) describes the same
// arm as the model library: for the shipped panda and puma560, MuJoCo's joint-space mass matrix
// (mj_fullM of qM after mj_forward) and bias forces (qfrc_bias = B(q,q') q' + k(q)) equal
// arm::model::mass_matrix and coriolis + gravity at reproducible random states, with armature and
// friction off. That is what makes the benchmark's MuJoCo rows a simulation of our arm. The
// same states also check MuJoCo's energies against ours, and the armature, damping, friction
// loss, actuator and option mappings are checked against the robot file.
//
// Tolerance: 1e-9 relative (Frobenius norm, absolute floor 1e-12), the same as the KDL cross-check
// and for the same reason: both sides are O(n) double-precision recursions (MuJoCo's CRB and RNE,
// ours CRBA and RNEA) on O(1) quantities, so round-off is ~1e-15 relative; the converter's own
// diagonalisation of each body inertia (principal axes for MJCF's quat + diaginertia) is exact
// to round-off too. (Letting MuJoCo 2.2.2 diagonalise fullinertia instead fails this test on
// the panda at 1.5e-8: its iterative 3x3 eigen-solver stops at ~1e-7 relative.) Any modelling
// difference (a frame, an axis sign, an inertia about the wrong point) shows up at 1e-3 or
// more, six orders above the bound.
#include "mjcf_from_model.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "arm/model/data.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/loaders.hpp"
#include "test_support.hpp"

namespace {

namespace am = arm::model;
namespace ab = arm::bench;
namespace support = arm::model::testing;

constexpr int kSamples = 50;
constexpr double kRelativeTolerance = 1e-9;
constexpr double kAbsoluteFloor = 1e-12;
constexpr double kDt = 1e-3;
constexpr unsigned kSeed = 8113u;

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Mujoco {
  ab::MjModelPtr m;
  ab::MjDataPtr d;
};

Mujoco compile(const am::RobotDescription& robot, const ab::MjcfOptions& options) {
  const std::string xml = ab::mjcf_from_model(robot, kDt, options);
  Mujoco mj;
  mj.m = ab::load_mjcf_string(xml);
  mj.d.reset(mj_makeData(mj.m.get()));
  return mj;
}

void set_state(Mujoco& mj, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  for (int i = 0; i < mj.m->nq; ++i) mj.d->qpos[i] = q[i];
  for (int i = 0; i < mj.m->nv; ++i) mj.d->qvel[i] = qd[i];
  mj_forward(mj.m.get(), mj.d.get());
}

Eigen::MatrixXd full_mass(const Mujoco& mj) {
  RowMajor dense(mj.m->nv, mj.m->nv);
  mj_fullM(mj.m.get(), dense.data(), mj.d->qM);
  return dense;
}

Eigen::VectorXd vec(const double* p, int n) { return Eigen::Map<const Eigen::VectorXd>(p, n); }

std::string format(const Eigen::MatrixXd& m) {
  const Eigen::IOFormat fmt(17, 0, ", ", ";\n", "", "", "[", "]");
  std::ostringstream os;
  os << m.format(fmt);
  return os.str();
}

class MjcfFromModelTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    try {
      robot_ = support::load_shipped(GetParam());
    } catch (const std::exception& e) {
      FAIL() << "cannot load shipped robot '" << GetParam() << "': " << e.what();
    }
    data_ = std::make_unique<am::Data>(model());
  }
  const am::Model& model() const { return robot_.model; }

  am::RobotDescription robot_;
  std::unique_ptr<am::Data> data_;
};

TEST_P(MjcfFromModelTest, CompilesWithTheSameJointsActuatorsAndOptions) {
  ab::MjcfOptions options;
  options.friction = false;
  const Mujoco mj = compile(robot_, options);
  const int n = model().dof();
  EXPECT_EQ(mj.m->nq, n);
  EXPECT_EQ(mj.m->nv, n);
  EXPECT_EQ(mj.m->nu, n);
  EXPECT_EQ(mj.m->nbody, n + 1);  // the world body and one per joint
  EXPECT_EQ(mj.m->ngeom, 0);
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    EXPECT_EQ(mj.m->jnt_type[i],
              model().bodies[i].joint.type == am::JointType::kRevolute ? mjJNT_HINGE : mjJNT_SLIDE);
    EXPECT_EQ(mj.m->jnt_limited[i], 0) << "joint " << i;
    EXPECT_EQ(mj.m->actuator_trnid[2 * i], i);
    EXPECT_EQ(mj.m->actuator_gear[6 * i], 1.0);
  }
  EXPECT_EQ(mj.m->opt.timestep, kDt);
  EXPECT_EQ(mj.m->opt.integrator, mjINT_EULER);
  EXPECT_TRUE(mj.m->opt.disableflags & mjDSBL_CONTACT);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(mj.m->opt.gravity[k], model().gravity[k]);

  options.integrator = ab::MjIntegrator::kRk4;
  EXPECT_EQ(compile(robot_, options).m->opt.integrator, mjINT_RK4);
}

TEST_P(MjcfFromModelTest, MassMatrixAndBiasForcesEqualTheModelLibrary) {
  ab::MjcfOptions options;
  options.motors_as_armature = false;
  options.friction = false;  // no damping and no friction loss
  Mujoco mj = compile(robot_, options);
  const int n = model().dof();

  std::mt19937 rng(kSeed);
  double worst_m = 0.0, worst_b = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const Eigen::VectorXd q = support::random_configuration(model(), rng);
    const Eigen::VectorXd qd = support::random_vector(n, 2.0, rng);
    set_state(mj, q, qd);

    const Eigen::MatrixXd m_ours = am::mass_matrix(model(), *data_, q);
    const Eigen::MatrixXd m_mj = full_mass(mj);
    const double em = support::relative_error(m_mj, m_ours, kAbsoluteFloor);
    worst_m = std::max(worst_m, em);
    EXPECT_LE(em, kRelativeTolerance) << "M(q) at sample " << s << "\nMuJoCo:\n"
                                      << format(m_mj) << "\nours:\n"
                                      << format(m_ours);

    const Eigen::VectorXd b_ours =
        am::coriolis(model(), *data_, q, qd) + am::gravity(model(), *data_, q);
    const Eigen::VectorXd b_mj = vec(mj.d->qfrc_bias, n);
    const double eb = support::relative_error(b_mj, b_ours, kAbsoluteFloor);
    worst_b = std::max(worst_b, eb);
    EXPECT_LE(eb, kRelativeTolerance)
        << "B q' + k at sample " << s << "\nMuJoCo: " << format(b_mj.transpose())
        << "\nours:   " << format(b_ours.transpose());
  }
  char worst[96];
  std::snprintf(worst, sizeof(worst), "M %.2e, B q' + k %.2e", worst_m, worst_b);
  RecordProperty("worst_relative_error", worst);
}

TEST_P(MjcfFromModelTest, EnergiesEqualTheModelLibrary) {
  // Both define U = -sum_i m_i g^T c_i (zero with every COM at the base origin) and
  // T = q'^T M q' / 2, so the two agree absolutely, not up to a constant.
  ab::MjcfOptions options;
  options.friction = false;
  options.energy = true;
  Mujoco mj = compile(robot_, options);
  std::mt19937 rng(kSeed + 1);
  for (int s = 0; s < kSamples; ++s) {
    const Eigen::VectorXd q = support::random_configuration(model(), rng);
    const Eigen::VectorXd qd = support::random_vector(model().dof(), 2.0, rng);
    set_state(mj, q, qd);
    const double u = am::potential_energy(model(), *data_, q);
    const double t = am::kinetic_energy(model(), *data_, q, qd);
    EXPECT_NEAR(mj.d->energy[0], u, kRelativeTolerance * std::max(std::abs(u), 1.0)) << s;
    EXPECT_NEAR(mj.d->energy[1], t, kRelativeTolerance * std::max(std::abs(t), 1.0)) << s;
  }
}

TEST_P(MjcfFromModelTest, ArmatureIsTheReflectedRotorInertiaAndFrictionMapsPerJoint) {
  ab::MjcfOptions options;
  options.motors_as_armature = true;
  options.friction = true;
  Mujoco mj = compile(robot_, options);
  const int n = model().dof();
  ASSERT_EQ(static_cast<int>(robot_.actuators.size()), n);

  Eigen::VectorXd armature(n);
  for (int i = 0; i < n; ++i) {
    const am::ActuatorSpec& a = robot_.actuators[static_cast<std::size_t>(i)];
    ASSERT_TRUE(a.motor.has_value()) << "joint " << i;
    ASSERT_TRUE(a.friction.has_value()) << "joint " << i;
    armature[i] = a.gear_ratio * a.gear_ratio * a.motor->rotor_inertia;
    EXPECT_DOUBLE_EQ(mj.m->dof_armature[i], armature[i]) << "joint " << i;
    EXPECT_DOUBLE_EQ(mj.m->dof_damping[i], a.friction->viscous) << "joint " << i;
    EXPECT_DOUBLE_EQ(mj.m->dof_frictionloss[i],
                     0.5 * (a.friction->coulomb_positive + a.friction->coulomb_negative))
        << "joint " << i;
  }

  // M_mujoco = M(q) + diag(N^2 J_m): the armature adds to the diagonal only.
  std::mt19937 rng(kSeed + 2);
  for (int s = 0; s < 10; ++s) {
    const Eigen::VectorXd q = support::random_configuration(model(), rng);
    set_state(mj, q, Eigen::VectorXd::Zero(n));
    const Eigen::MatrixXd expected =
        am::mass_matrix(model(), *data_, q) + Eigen::MatrixXd(armature.asDiagonal());
    EXPECT_LE(support::relative_error(full_mass(mj), expected, kAbsoluteFloor), kRelativeTolerance)
        << "sample " << s;
  }

  // The motors: ctrl is the joint torque (gear 1).
  const Eigen::VectorXd tau = support::random_vector(n, 5.0, rng);
  for (int i = 0; i < n; ++i) mj.d->ctrl[i] = tau[i];
  mj_forward(mj.m.get(), mj.d.get());
  EXPECT_LE(support::relative_error(vec(mj.d->qfrc_actuator, n), tau, kAbsoluteFloor),
            kRelativeTolerance);
}

TEST(MjcfFromModel, RefusesABadTimestep) {
  const am::RobotDescription robot = support::load_shipped("planar_2link");
  EXPECT_THROW((void)ab::mjcf_from_model(robot, 0.0, false), am::ModelError);
  EXPECT_THROW((void)ab::mjcf_from_model(robot, -1e-3, false), am::ModelError);
  EXPECT_THROW((void)ab::mjcf_from_model(robot, std::nan(""), false), am::ModelError);
}

INSTANTIATE_TEST_SUITE_P(ShippedArms, MjcfFromModelTest, ::testing::Values("panda", "puma560"),
                         support::RobotName());

}  // namespace
