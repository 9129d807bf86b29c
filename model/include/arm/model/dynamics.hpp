// Rigid-body dynamics of Koditschek (1987)'s eq. 15: M(q) q'' + B(q, q') q' + k(q) = tau.
// Inverse dynamics is the recursive Newton-Euler algorithm, M(q) the composite-rigid-body
// algorithm (Featherstone, Rigid Body Dynamics Algorithms, 2008, ch. 5 and 6).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "arm/model/data.hpp"
#include "arm/model/model.hpp"

namespace arm::model {

/// tau = M(q) q'' + B(q, q') q' + k(q) [N m | N]; result in data.tau.
const Eigen::VectorXd& inverse_dynamics(const Model& model, Data& data, const Eigen::VectorXd& q,
                                        const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd);

/// The Coriolis and centripetal term B(q, q') q' [N m]; result in data.coriolis.
const Eigen::VectorXd& coriolis(const Model& model, Data& data, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd);

/// The gravity term k(q) = dU/dq [N m]; result in data.gravity.
const Eigen::VectorXd& gravity(const Model& model, Data& data, const Eigen::VectorXd& q);

/// M(q) [kg m^2], symmetric positive definite; result in data.mass.
const Eigen::MatrixXd& mass_matrix(const Model& model, Data& data, const Eigen::VectorXd& q);

/// q'' = M(q)^-1 (tau - B(q, q') q' - k(q)) [rad/s^2]; result in data.qdd.
const Eigen::VectorXd& forward_dynamics(const Model& model, Data& data, const Eigen::VectorXd& q,
                                        const Eigen::VectorXd& qd, const Eigen::VectorXd& tau);

/// Kinetic energy (1/2) q'^T M(q) q' [J], summed over the bodies' own velocities.
double kinetic_energy(const Model& model, Data& data, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& qd);

/// Potential energy U(q) = -sum_i m_i g^T c_i(q) [J], zero with every COM at the base origin.
double potential_energy(const Model& model, Data& data, const Eigen::VectorXd& q);

/// Extremes of the eigenvalues of M(q) over the joint range (Koditschek (1987)'s nu_M and mu_M,
/// used by Proposition 5 and Theorem 4), from `samples` configurations drawn uniformly inside the
/// joint limits (infinite limits are clamped to [-pi, pi]) with a reproducible random generator.
struct InertiaBounds {
  double smallest = 0.0;       ///< nu_M: min over samples of lambda_min(M(q)) [kg m^2]
  double largest = 0.0;        ///< mu_M: max over samples of lambda_max(M(q)) [kg m^2]
  Eigen::VectorXd q_smallest;  ///< where the smallest was found
  Eigen::VectorXd q_largest;   ///< where the largest was found
  int samples = 0;
};
InertiaBounds sample_inertia_bounds(const Model& model, int samples, std::uint64_t seed);

/// Throws ModelError naming `what` unless v has model.dof() entries, all finite.
void check_joint_vector(const Model& model, const Eigen::VectorXd& v, const char* what);

}  // namespace arm::model
