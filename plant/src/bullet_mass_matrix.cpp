#include "bullet_mass_matrix.hpp"

#include <BulletInverseDynamics/MultiBodyTree.hpp>
#include <InverseDynamics/btMultiBodyTreeCreator.hpp>
#include <type_traits>

#include "arm/plant/plant.hpp"

namespace arm::plant::detail {

namespace bid = btInverseDynamics;

// The -float64 libraries are built with BT_USE_DOUBLE_PRECISION; without it here idScalar would
// be float and every call a mismatched ABI.
static_assert(std::is_same_v<idScalar, double>, "BT_USE_DOUBLE_PRECISION must be defined");

struct BulletMassMatrix::Tree {
  explicit Tree(int dof) : q(dof), mass(dof, dof) {}
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;
  ~Tree() { delete tree; }  // allocated by CreateMultiBodyTree with Bullet's aligned new
  bid::MultiBodyTree* tree = nullptr;
  bid::vecx q;
  bid::matxx mass;
};

BulletMassMatrix::BulletMassMatrix(const btMultiBody& multibody)
    : tree_(std::make_unique<Tree>(multibody.getNumDofs())) {
  bid::btMultiBodyTreeCreator creator;
  if (creator.createFromBtMultiBody(&multibody) != 0) {
    throw PlantError("Bullet's InverseDynamics could not read the multibody");
  }
  tree_->tree = bid::CreateMultiBodyTree(creator);
  if (tree_->tree == nullptr || tree_->tree->numDoFs() != multibody.getNumDofs()) {
    throw PlantError("Bullet's InverseDynamics refused the multibody's mass properties");
  }
}

BulletMassMatrix::~BulletMassMatrix() = default;

void BulletMassMatrix::compute(const btMultiBody& multibody, Eigen::MatrixXd& out) {
  const int n = multibody.getNumDofs();
  for (int i = 0; i < n; ++i) tree_->q(i) = multibody.getJointPos(i);
  // Kinematics updated from q, the matrix zeroed, both triangles filled.
  if (tree_->tree->calculateMassMatrix(tree_->q, &tree_->mass) != 0) {
    throw PlantError("Bullet's InverseDynamics could not compute the mass matrix");
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) out(i, j) = tree_->mass(i, j);
  }
}

}  // namespace arm::plant::detail
