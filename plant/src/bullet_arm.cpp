#include "bullet_arm.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

namespace arm::plant::detail {

namespace {

btVector3 bt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

btQuaternion bt_quat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return {q.x(), q.y(), q.z(), q.w()};
}

// Bullet wants each link's frame at its COM along its principal axes (diagonal inertia).
struct LinkFrame {
  Eigen::Isometry3d body_T_link = Eigen::Isometry3d::Identity();
  Eigen::Vector3d principal = Eigen::Vector3d::Zero();
  double mass = 0.0;
};

// Bullet's articulated-body recursion divides by link masses and moments, and the plant's
// Cholesky factor of M(q) needs M positive definite: a massless or inertia-free body (an
// idealised one of a published table) gets a floor this small.
constexpr double kMassFloor = 1e-9;      // [kg]
constexpr double kInertiaFloor = 1e-12;  // [kg m^2]
LinkFrame link_frame(const model::Inertial& in) {
  LinkFrame f;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(in.inertia_com);
  Eigen::Matrix3d r = eig.eigenvectors();
  if (r.determinant() < 0) r.col(2) = -r.col(2);
  f.body_T_link.linear() = r;
  f.body_T_link.translation() = in.com;
  f.principal = eig.eigenvalues().cwiseMax(kInertiaFloor);
  f.mass = std::max(in.mass, kMassFloor);
  return f;
}

}  // namespace

BulletArm::BulletArm(const model::Model& model, const Eigen::Vector3d& gravity)
    : n_(model.dof()), gravity_(gravity) {
  mb_ = std::make_unique<btMultiBody>(n_, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true,
                                      /*canSleep=*/false);
  mb_->setBaseWorldTransform(btTransform::getIdentity());
  std::vector<LinkFrame> frames(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i) {
    const model::Body& b = model.bodies[i];
    frames[i] = link_frame(b.inertial);
    const LinkFrame& f = frames[i];
    const Eigen::Isometry3d parent_body_T_parent_link =
        b.parent < 0 ? Eigen::Isometry3d::Identity() : frames[b.parent].body_T_link;
    const Eigen::Isometry3d parent_link_T_joint =
        parent_body_T_parent_link.inverse() * b.joint.origin;
    const btVector3 pivot_in_parent = bt(parent_link_T_joint.translation());
    const Eigen::Isometry3d parent_link_T_link = parent_link_T_joint * f.body_T_link;
    const Eigen::Matrix3d rp = f.body_T_link.linear();
    // Normalised after the rotation: Bullet's InverseDynamics tree (bullet_tree_dynamics) wants
    // |axis| = 1 to a few ulp (else it warns and normalises its own copy only).
    const btVector3 axis = bt((rp.transpose() * b.joint.axis).normalized());
    const btVector3 pivot_to_com = bt(rp.transpose() * b.inertial.com);
    const btQuaternion parent_to_this = bt_quat(parent_link_T_link.linear().transpose());
    // Link i is body i; its parent link is its parent body (-1: the fixed base).
    if (b.joint.type == model::JointType::kRevolute) {
      mb_->setupRevolute(i, f.mass, bt(f.principal), b.parent, parent_to_this, axis,
                         pivot_in_parent, pivot_to_com, true);
    } else {
      mb_->setupPrismatic(i, f.mass, bt(f.principal), b.parent, parent_to_this, axis,
                          pivot_in_parent, pivot_to_com, true);
    }
  }
  mb_->finalizeMultiDof();
  // Bullet's defaults damp every link and cap joint rates at 100 rad/s; the damping would be
  // friction nobody asked for, and the cap (which set_velocity keeps, as Bullet's own velocity
  // updates do) at 1e9 rad/s only bounds a diverging run, keeping its state finite.
  mb_->setLinearDamping(0.0);
  mb_->setAngularDamping(0.0);
  mb_->setMaxCoordinateVelocity(1e9);
  mb_->setUseGyroTerm(true);
  mb_->setHasSelfCollision(false);
  tree_ = std::make_unique<BulletTreeDynamics>(*mb_, gravity_);
}

BulletArm::~BulletArm() = default;

void BulletArm::set_joint(int j, double q, double qd) {
  mb_->setJointPos(j, q);
  mb_->setJointVel(j, qd);
}

void BulletArm::articulated_body_step(const Eigen::VectorXd& tau, double h) {
  // Gravity as btMultiBodyDynamicsWorld::solveExternalForces applies it: m g on every link.
  const btVector3 g = bt(gravity_);
  for (int i = 0; i < n_; ++i) {
    mb_->addLinkForce(i, g * mb_->getLinkMass(i));
    mb_->addJointTorque(i, tau[i]);
  }
  // isConstraintPass = false: external forces in, and v += h qdd applied inside (Bullet's
  // applyDeltaVeeMultiDof); h = 0 only computes the factorisation.
  mb_->computeAccelerationsArticulatedBodyAlgorithmMultiDof(h, scratch_r_, scratch_v_, scratch_m_,
                                                            false, false, false);
  mb_->clearForcesAndTorques();
}

void BulletArm::advance_positions(double h) { mb_->stepPositionsMultiDof(h); }

double BulletArm::kinetic_energy() const {
  const int links = mb_->getNumLinks();
  std::vector<btVector3> omega(links + 1), vel(links + 1);
  mb_->compTreeLinkVelocities(omega.data(), vel.data());
  double ke = 0.0;
  for (int i = 0; i < links; ++i) {
    const btVector3& w = omega[i + 1];
    const btVector3 inertia = mb_->getLinkInertia(i);
    ke += 0.5 * mb_->getLinkMass(i) * vel[i + 1].length2() +
          0.5 * (inertia.x() * w.x() * w.x() + inertia.y() * w.y() * w.y() +
                 inertia.z() * w.z() * w.z());
  }
  return ke;
}

double BulletArm::potential_energy() const {
  double u = 0.0;
  for (int i = 0; i < mb_->getNumLinks(); ++i) {
    const btVector3 c = mb_->localPosToWorld(i, btVector3(0, 0, 0));
    u -= mb_->getLinkMass(i) * (gravity_.x() * c.x() + gravity_.y() * c.y() + gravity_.z() * c.z());
  }
  return u;
}

}  // namespace arm::plant::detail
