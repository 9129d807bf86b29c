#include "test_support.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "arm/model/dynamics.hpp"
#include "arm/model/parameters.hpp"

namespace arm::model::testing {

RobotDescription load_shipped(const std::string& name) {
  return load_robot(name, {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
}

std::vector<std::string> shipped_robots() {
  return {"pendulum_1dof", "planar_2link", "puma560", "panda"};
}

Eigen::VectorXd random_configuration(const Model& model, std::mt19937& rng) {
  Eigen::VectorXd q(model.dof());
  for (int i = 0; i < model.dof(); ++i) {
    const Joint& j = model.bodies[i].joint;
    const double lo = std::max(j.lower, -std::numbers::pi);
    const double hi = std::min(j.upper, std::numbers::pi);
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

Eigen::VectorXd random_vector(int n, double bound, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-bound, bound);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref, double floor) {
  return (a - ref).norm() / std::max(ref.norm(), floor);
}

Eigen::VectorXd random_parameters(const Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.1, 2.0);
  std::uniform_real_distribution<double> c(-0.2, 0.2);
  Eigen::VectorXd p(kParametersPerBody * model.dof());
  for (int i = 0; i < model.dof(); ++i) {
    Inertial in;
    in.mass = u(rng);
    in.com = Eigen::Vector3d(c(rng), c(rng), c(rng));
    // Principal moments from a box of random sides (always satisfies the triangle
    // inequalities), rotated by a random rotation.
    const double x = u(rng) * 0.3, y = u(rng) * 0.3, z = u(rng) * 0.3;
    const Eigen::Vector3d principal =
        in.mass / 12.0 * Eigen::Vector3d(y * y + z * z, x * x + z * z, x * x + y * y);
    const Eigen::Matrix3d r =
        Eigen::Quaterniond(Eigen::Vector4d::NullaryExpr([&](Eigen::Index) { return c(rng); }) +
                           Eigen::Vector4d(0.5, 0, 0, 0))
            .normalized()
            .toRotationMatrix();
    in.inertia_com = r * principal.asDiagonal() * r.transpose();
    p.segment<kParametersPerBody>(kParametersPerBody * i) = body_parameters(in);
  }
  return p;
}

void rk4_step(const Model& m, Data& d, Eigen::VectorXd& q, Eigen::VectorXd& qd,
              const Eigen::VectorXd& tau, double h) {
  const Eigen::VectorXd a1 = forward_dynamics(m, d, q, qd, tau);
  const Eigen::VectorXd v2 = qd + 0.5 * h * a1;
  const Eigen::VectorXd a2 = forward_dynamics(m, d, q + 0.5 * h * qd, v2, tau);
  const Eigen::VectorXd v3 = qd + 0.5 * h * a2;
  const Eigen::VectorXd a3 = forward_dynamics(m, d, q + 0.5 * h * v2, v3, tau);
  const Eigen::VectorXd v4 = qd + h * a3;
  const Eigen::VectorXd a4 = forward_dynamics(m, d, q + h * v3, v4, tau);
  q += h / 6.0 * (qd + 2.0 * v2 + 2.0 * v3 + v4);
  qd += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

}  // namespace arm::model::testing
