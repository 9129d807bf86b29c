#include "bullet_tree_dynamics.hpp"

#include <BulletInverseDynamics/MultiBodyTree.hpp>
#include <InverseDynamics/btMultiBodyTreeCreator.hpp>
#include <type_traits>

#include "arm/plant/plant.hpp"

namespace arm::plant::detail {

namespace bid = btInverseDynamics;

// The -float64 libraries are built with BT_USE_DOUBLE_PRECISION; without it here idScalar would
// be float and every call a mismatched ABI.
static_assert(std::is_same_v<idScalar, double>, "BT_USE_DOUBLE_PRECISION must be defined");

struct BulletTreeDynamics::Tree {
  // The mass matrix starts at zero: calculateMassMatrix without initialize_matrix writes the
  // same entries every call (the lower triangle's entries of each joint and its ancestors; the
  // others, of joints on different branches, stay zero), so zeroing it once is enough
  // (MultiBodyTree.hpp's note on initialize_matrix).
  explicit Tree(int dof) : q(dof), qd(dof), qdd(dof), forces(dof), mass(dof, dof) {
    qdd.setZero();
    mass.setZero();
  }
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;
  ~Tree() { delete tree; }  // allocated by CreateMultiBodyTree with Bullet's aligned new
  bid::MultiBodyTree* tree = nullptr;
  bid::vecx q, qd, qdd, forces;  // qdd stays zero: the inverse dynamics at q'' = 0 is b
  bid::matxx mass;  // row-major; only its lower triangle is current after mass_and_bias

  void read_positions(const btMultiBody& multibody) {
    for (int i = 0; i < q.size(); ++i) q(i) = multibody.getJointPos(i);
  }
  // M and b at (q, qd), into the caller's matrix (both triangles, or the lower one and the
  // diagonal only, the upper left as it was) and vector.
  void mass_and_bias(Eigen::MatrixXd& out_mass, Eigen::VectorXd& bias, bool both_triangles);
  void copy_mass(Eigen::MatrixXd& out) const {
    const int n = q.size();
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) out(i, j) = mass(i, j);
    }
  }
  // From the lower triangle of `mass` (row-major: entry (i, j) at i n + j), into the lower
  // triangle of `out`, and its upper one too if `mirror`.
  void copy_lower(Eigen::MatrixXd& out, bool mirror) const {
    const int n = q.size();
    const double* m = mass.getBufferPointer();
    for (int j = 0; j < n; ++j) {
      for (int i = j; i < n; ++i) out(i, j) = m[i * n + j];
    }
    if (!mirror) return;
    for (int j = 1; j < n; ++j) {
      for (int i = 0; i < j; ++i) out(i, j) = m[j * n + i];
    }
  }
};

BulletTreeDynamics::BulletTreeDynamics(const btMultiBody& multibody, const Eigen::Vector3d& gravity)
    : tree_(std::make_unique<Tree>(multibody.getNumDofs())) {
  bid::btMultiBodyTreeCreator creator;
  if (creator.createFromBtMultiBody(&multibody) != 0) {
    throw PlantError("Bullet's InverseDynamics could not read the multibody");
  }
  tree_->tree = bid::CreateMultiBodyTree(creator);
  if (tree_->tree == nullptr || tree_->tree->numDoFs() != multibody.getNumDofs()) {
    throw PlantError("Bullet's InverseDynamics refused the multibody's mass properties");
  }
  bid::vec3 g;
  g(0) = gravity.x();
  g(1) = gravity.y();
  g(2) = gravity.z();
  if (tree_->tree->setGravityInWorldFrame(g) != 0) {
    throw PlantError("Bullet's InverseDynamics refused the gravity vector");
  }
}

BulletTreeDynamics::~BulletTreeDynamics() = default;

void BulletTreeDynamics::compute(const btMultiBody& multibody, Eigen::MatrixXd& out) {
  tree_->read_positions(multibody);
  // Kinematics updated from q, the matrix zeroed, both triangles filled.
  if (tree_->tree->calculateMassMatrix(tree_->q, &tree_->mass) != 0) {
    throw PlantError("Bullet's InverseDynamics could not compute the mass matrix");
  }
  tree_->copy_mass(out);
}

void BulletTreeDynamics::compute(const btMultiBody& multibody, Eigen::MatrixXd& mass,
                                 Eigen::VectorXd& bias) {
  tree_->read_positions(multibody);
  const int n = tree_->q.size();
  for (int i = 0; i < n; ++i) tree_->qd(i) = multibody.getJointVel(i);
  tree_->mass_and_bias(mass, bias, /*both_triangles=*/true);
}

void BulletTreeDynamics::compute(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                 Eigen::MatrixXd& mass, Eigen::VectorXd& bias) {
  const int n = tree_->q.size();
  for (int i = 0; i < n; ++i) {
    tree_->q(i) = q[i];
    tree_->qd(i) = qd[i];
  }
  tree_->mass_and_bias(mass, bias, /*both_triangles=*/false);
}

void BulletTreeDynamics::compute_bias(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                      Eigen::VectorXd& bias) {
  const int n = tree_->q.size();
  for (int i = 0; i < n; ++i) {
    tree_->q(i) = q[i];
    tree_->qd(i) = qd[i];
  }
  if (tree_->tree->calculateInverseDynamics(tree_->q, tree_->qd, tree_->qdd, &tree_->forces) != 0) {
    throw PlantError("Bullet's InverseDynamics could not compute the bias forces");
  }
  for (int i = 0; i < n; ++i) bias[i] = tree_->forces(i);
}

void BulletTreeDynamics::Tree::mass_and_bias(Eigen::MatrixXd& out_mass, Eigen::VectorXd& bias,
                                             bool both_triangles) {
  const int n = q.size();
  // The Newton-Euler pass updates the tree's kinematics (positions, velocities, accelerations)
  // from (q, q', 0); the mass matrix then skips its own position update (update_kinematics =
  // false: it reads only the bodies' rotations and offsets from their parents, which the pass
  // has just set), does not zero the matrix (initialize_matrix = false: see the constructor)
  // and fills only its lower triangle (set_lower_triangular_matrix = false; the copy mirrors
  // it when both triangles are wanted).
  if (tree->calculateInverseDynamics(q, qd, qdd, &forces) != 0) {
    throw PlantError("Bullet's InverseDynamics could not compute the bias forces");
  }
  if (tree->calculateMassMatrix(q, /*update_kinematics=*/false,
                                /*initialize_matrix=*/false,
                                /*set_lower_triangular_matrix=*/false, &mass) != 0) {
    throw PlantError("Bullet's InverseDynamics could not compute the mass matrix");
  }
  for (int i = 0; i < n; ++i) bias[i] = forces(i);
  copy_lower(out_mass, both_triangles);
}

}  // namespace arm::plant::detail
