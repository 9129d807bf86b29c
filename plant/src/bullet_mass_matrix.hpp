// The joint-space mass matrix M(q) of a fixed-base btMultiBody from Bullet's own
// composite-rigid-body algorithm (internal): BulletInverseDynamics' MultiBodyTree, built from
// the multibody's links by btMultiBodyTreeCreator (Bullet's InverseDynamics utilities), so it has
// the multibody's masses, principal inertias, COM offsets and joint frames exactly.
// MultiBodyTree::calculateMassMatrix is Walker and Orin's "method 3" (M. W. Walker, D. E. Orin,
// "Efficient dynamic simulation of robotic mechanisms", ASME J. Dyn. Syst. Meas. Control 104,
// 1982), Featherstone's CRBA: O(n^2), no allocation after construction.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Core>
#include <memory>

namespace arm::plant::detail {

class BulletMassMatrix {
 public:
  /// Builds the tree from the multibody's links as they are now (masses and frames are fixed
  /// at setup; a changed multibody needs a new BulletMassMatrix). Throws PlantError when Bullet
  /// refuses the tree.
  explicit BulletMassMatrix(const btMultiBody& multibody);
  ~BulletMassMatrix();
  BulletMassMatrix(const BulletMassMatrix&) = delete;
  BulletMassMatrix& operator=(const BulletMassMatrix&) = delete;

  /// M at the multibody's current joint positions, into `out` (n x n, sized by the caller).
  void compute(const btMultiBody& multibody, Eigen::MatrixXd& out);

 private:
  struct Tree;  // keeps Bullet's InverseDynamics headers out of this one
  std::unique_ptr<Tree> tree_;
};

}  // namespace arm::plant::detail
