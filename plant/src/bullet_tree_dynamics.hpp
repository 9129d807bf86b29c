// The joint-space dynamics of a fixed-base btMultiBody from Bullet's own InverseDynamics library
// (internal): BulletInverseDynamics' MultiBodyTree, built from the multibody's links by
// btMultiBodyTreeCreator (Bullet's InverseDynamics utilities), so it has the multibody's masses,
// principal inertias, COM offsets and joint frames exactly. Two results per state:
//   M(q)      MultiBodyTree::calculateMassMatrix, Walker and Orin's "method 3" (M. W. Walker,
//             D. E. Orin, "Efficient dynamic simulation of robotic mechanisms", ASME J. Dyn. Syst.
//             Meas. Control 104, 1982), Featherstone's CRBA: O(n^2);
//   b(q, q')  = B(q, q') q' + k(q), MultiBodyTree::calculateInverseDynamics at q'' = 0, the
//             recursive Newton-Euler algorithm (J. Y. S. Luh, M. W. Walker, R. P. C. Paul,
//             "On-line computational scheme for mechanical manipulators", ASME J. Dyn. Syst.
//             Meas. Control 102, 1980): O(n). The tree's gravity is the plant's (the tree's own
//             default is (0, 0, -9.8) m/s^2); it enters as the base accelerating at -g, so b
//             holds k(q) with the model library's sign (the torque that holds the arm).
// No allocation after construction.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Core>
#include <memory>

namespace arm::plant::detail {

class BulletTreeDynamics {
 public:
  /// Builds the tree from the multibody's links as they are now (masses and frames are fixed
  /// at setup; a changed multibody needs a new BulletTreeDynamics), with gravity `gravity` [m/s^2]
  /// in the base frame. Throws PlantError when Bullet refuses the tree.
  BulletTreeDynamics(const btMultiBody& multibody, const Eigen::Vector3d& gravity);
  ~BulletTreeDynamics();
  BulletTreeDynamics(const BulletTreeDynamics&) = delete;
  BulletTreeDynamics& operator=(const BulletTreeDynamics&) = delete;

  /// M at the multibody's current joint positions, into `out` (n x n, sized by the caller).
  void compute(const btMultiBody& multibody, Eigen::MatrixXd& out);

  /// M and b = B(q, q') q' + k(q) at the multibody's current joint positions and velocities,
  /// into `mass` (n x n) and `bias` (n), sized by the caller. The inverse-dynamics pass computes
  /// the tree's position kinematics, which the mass matrix then reuses.
  void compute(const btMultiBody& multibody, Eigen::MatrixXd& mass, Eigen::VectorXd& bias);

  /// The same at the joint positions `q` and velocities `qd` (n each) instead of the
  /// multibody's: a stage of the plant's RK4 step, which leaves the multibody where it is.
  /// Fills only the lower triangle and diagonal of `mass` (all that the plant's Cholesky
  /// factor reads); the entries above the diagonal are left as they were.
  void compute(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::MatrixXd& mass,
               Eigen::VectorXd& bias);

  /// b alone at (q, qd) (the Newton-Euler pass, no mass matrix).
  void compute_bias(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::VectorXd& bias);

 private:
  struct Tree;  // keeps Bullet's InverseDynamics headers out of this one
  std::unique_ptr<Tree> tree_;
};

}  // namespace arm::plant::detail
