// The Bullet multibody of one arm (internal): one Bullet link per body of the model, stepped
// directly through btMultiBody's own integrator stages (no btMultiBodyDynamicsWorld, no
// colliders, no Bullet constraint rows). A step is split so that the plant can put its own
// joint-space impulses (transmissions, friction, stops) between the two halves of Bullet's
// semi-implicit Euler step:
//   advance_velocities(tau, h)   v_free = v + h M(q)^-1 (tau + gravity - velocity products)
//                                (Featherstone's articulated-body algorithm in Bullet)
//   mass_matrix(M)               M(q), Bullet's composite-rigid-body algorithm
//                                (BulletInverseDynamics, see bullet_mass_matrix.hpp)
//   set velocities               v+ = v_free + M^-1 (joint impulses) (the plant's solve)
//   advance_positions(h)         q+ = q + h v+
// This is what btMultiBodyDynamicsWorld::stepSimulation does with one multibody and no
// contacts (btMultiBodyDynamicsWorld.cpp of Bullet 3.24: solveExternalForces adds m g to every
// link and calls computeAccelerationsArticulatedBodyAlgorithmMultiDof, the constraint solver
// adds impulses through the links' response, and integrateMultiBodyTransforms calls
// stepPositionsMultiDof), minus the world's broadphase, island and solver bookkeeping. Bullet's
// solver gets the response one unit impulse at a time (calcAccelerationDeltasMultiDof, an
// articulated-body pass each, n passes for M^-1); the plant factors M once per step instead,
// which is the same matrix (tests/plant/bullet_mass_matrix_test.cpp) at a fraction of the cost.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Core>
#include <memory>

#include "arm/model/model.hpp"
#include "bullet_mass_matrix.hpp"

namespace arm::plant::detail {

class BulletArm {
 public:
  BulletArm(const model::Model& model, const Eigen::Vector3d& gravity);
  ~BulletArm();
  BulletArm(const BulletArm&) = delete;
  BulletArm& operator=(const BulletArm&) = delete;

  [[nodiscard]] int dof() const { return n_; }
  [[nodiscard]] double q(int j) const { return mb_->getJointPos(j); }
  [[nodiscard]] double qd(int j) const { return mb_->getJointVel(j); }
  void set_joint(int j, double q, double qd);
  void set_velocity(int j, double qd) { mb_->setJointVel(j, qd); }

  /// The velocity half of a semi-implicit Euler step: q' += h M^-1 (tau + gravity - B(q,q')q').
  void advance_velocities(const Eigen::VectorXd& tau, double h);

  /// M(q) at the current joint positions into `out` (n x n), from Bullet's InverseDynamics.
  void mass_matrix(Eigen::MatrixXd& out) { mass_->compute(*mb_, out); }

  /// The multibody itself (for tests that compare against Bullet's own routines).
  [[nodiscard]] const btMultiBody& multibody() const { return *mb_; }

  /// The position half: q += h q' (exact for revolute and prismatic joints).
  void advance_positions(double h);

  /// [J] kinetic energy of every link, and their gravity potential.
  [[nodiscard]] double kinetic_energy() const;
  [[nodiscard]] double potential_energy() const;

 private:
  int n_ = 0;
  Eigen::Vector3d gravity_;
  std::unique_ptr<btMultiBody> mb_;
  // Bullet's scratch space, kept so that a step allocates nothing.
  btAlignedObjectArray<btScalar> scratch_r_;
  btAlignedObjectArray<btVector3> scratch_v_;
  btAlignedObjectArray<btMatrix3x3> scratch_m_;
  std::unique_ptr<BulletMassMatrix> mass_;
};

}  // namespace arm::plant::detail
