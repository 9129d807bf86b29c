// The Bullet multibody of one arm (internal): one Bullet link per body of the model, stepped
// through Bullet's own dynamics and integrator stages (no btMultiBodyDynamicsWorld, no
// colliders, no Bullet constraint rows; the plant's contact detection is contact_world.hpp's).
// The plant puts its own joint-space solve (transmissions, friction, stops, contacts) between
// the two halves of a semi-implicit Euler step:
//   dynamics(M, b)          M(q) and b = B(q, q') q' + k(q) at the step's start, from the
//                           BulletInverseDynamics tree of this multibody (bullet_tree_dynamics.hpp:
//                           its composite-rigid-body algorithm and its Newton-Euler pass at
//                           q'' = 0, sharing one kinematics pass)
//   set_velocity            v+ = v + M^-1 (h (tau - b) + joint impulses), the plant's solve on
//                           one Cholesky factor per step (plant.cpp), capped as Bullet caps it
//   advance_positions(h)    q+ = q + h v+, Bullet's position step
// This is the step btMultiBodyDynamicsWorld::stepSimulation takes with one multibody and no
// contacts (btMultiBodyDynamicsWorld.cpp of Bullet 3.24: solveExternalForces adds m g to every
// link and calls computeAccelerationsArticulatedBodyAlgorithmMultiDof for v_free = v + h M^-1
// (tau - b), the constraint solver adds impulses through the links' response, and
// integrateMultiBodyTransforms calls stepPositionsMultiDof), minus the world's broadphase,
// island and solver bookkeeping, and with two of its passes replaced by the same quantities
// from the tree: the articulated-body pass (Featherstone's ABA, about half of the plant's step
// when it ran) by b, since the one Cholesky factor of K = M + (the rotors) that the plant forms
// per step gives the free motion together with the transmission rows (plant.cpp's file comment);
// and the solver's responses, one unit impulse at a time (calcAccelerationDeltasMultiDof, an
// articulated-body pass each, n passes for M^-1), by that same factor.
// tests/plant/bullet_tree_dynamics_test.cpp shows both equal to Bullet's own to round-off;
// articulated_body_step keeps Bullet's pass as their reference.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Core>
#include <algorithm>
#include <memory>

#include "arm/model/model.hpp"
#include "bullet_tree_dynamics.hpp"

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
  /// Sets q'_j clamped to the multibody's max coordinate velocity, as Bullet's own velocity
  /// updates clamp it (btMultiBody::applyDeltaVeeMultiDof); returns the value set.
  double set_velocity(int j, double qd) {
    const double cap = mb_->getMaxCoordinateVelocity();
    const double clamped = std::clamp(qd, -cap, cap);
    mb_->setJointVel(j, clamped);
    return clamped;
  }

  /// [rad/s] the cap set_velocity applies.
  [[nodiscard]] double max_velocity() const { return mb_->getMaxCoordinateVelocity(); }

  /// M(q) [kg m^2] and b(q, q') = B(q, q') q' + k(q) [N m | N] at the current joint positions
  /// and velocities into `mass` (n x n) and `bias` (n), from Bullet's InverseDynamics: the
  /// links' free acceleration is M^-1 (tau - b). No allocation.
  void dynamics(Eigen::MatrixXd& mass, Eigen::VectorXd& bias) { tree_->compute(*mb_, mass, bias); }

  /// The same at the joint state (q, qd) (n each), the multibody left where it is; fills only
  /// the lower triangle and diagonal of `mass` (the upper one is left as it was).
  void dynamics_at(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::MatrixXd& mass,
                   Eigen::VectorXd& bias) {
    tree_->compute(q, qd, mass, bias);
  }
  /// b alone at (q, qd).
  void bias_at(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::VectorXd& bias) {
    tree_->compute_bias(q, qd, bias);
  }

  /// M(q) alone at the current joint positions into `out` (n x n).
  void mass_matrix(Eigen::MatrixXd& out) { tree_->compute(*mb_, out); }

  /// Bullet's own velocity half-step, which the plant does not take (see above); the reference
  /// of the tests: q' += h M^-1 (tau - b) by Featherstone's articulated-body algorithm
  /// (computeAccelerationsArticulatedBodyAlgorithmMultiDof, gravity as m g on every link), and
  /// with h = 0 the articulated inertias that calcAccelerationDeltasMultiDof reads. Allocates
  /// Bullet's scratch space on first use.
  void articulated_body_step(const Eigen::VectorXd& tau, double h);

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
  // Bullet's scratch space for articulated_body_step.
  btAlignedObjectArray<btScalar> scratch_r_;
  btAlignedObjectArray<btVector3> scratch_v_;
  btAlignedObjectArray<btMatrix3x3> scratch_m_;
  std::unique_ptr<BulletTreeDynamics> tree_;
};

}  // namespace arm::plant::detail
