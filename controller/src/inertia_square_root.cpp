// Computed torque in the inertia square-root coordinates, Koditschek (1987), eq. (33), sec. 5.2.2.
//
// If M(q) = N(q) N(q)^T with N = Dh^T for some map h: J -> R^n, then z1 = h(q), z2 = N^T q',
// v = N^-1 (u - k(q))  turns eq. 24 into the double integrator z1' = z2, z2' = v (eq. 30), and
//   u = N v_d + k(q),   v_d = z_r'' - kd (z2 - z_r2) - kp (z1 - z_r1)          (eq. 33, eq. 31)
// with z_r1 = h(q_r), z_r2 = N^T q_r'. No Coriolis term is needed: B q' = N N'^T q' (the proof
// under eq. 33). The map h exists exactly when the metric M is flat (Riemann 1854): its
// curvature tensor vanishes.
//
// What this file does: configure() computes the Riemann curvature of the metric M(q) by
// central finite differences (Christoffel symbols from dM/dq, then their derivatives) at
// reproducible random sample configurations and refuses the law, naming the largest curvature
// component and where, on arms whose metric is not flat. Tolerance: |R| <= 1e-5 rad^-2 (plus 1e-5
// of the size of the terms that make up R). Gamma and R do not change when M is scaled, so an
// absolute threshold in rad^-2 is meaningful: nested central differences at step 1e-4 rad leave
// ~eps / h^2 = 1e-7 rad^-2 of rounding (measured 8e-8 on a constant M), while the shipped coupled
// arms have components of 0.4 to 2.5 rad^-2. Of the flat metrics it constructs h only for constant
// M (then N = L, the Cholesky factor of M = L L^T, and h(q) = L^T q); a flat metric that varies
// with q needs h by integrating N along paths, which is not built yet: refused with that reason.
// Scalar gains kp [1/s^2], kd [1/s], the same on every z coordinate.
//
// Signs: e = q - q_r. The scan's eq. 33 (v = N^-1 (u - k)) and u_d = Dh^T v_d + k agree with the
// code.
//
// Lyapunov function (the double integrator's, in z):
//   V = 1/2 |z2 - z_r2|^2 + 1/2 kp |z1 - z_r1|^2 = 1/2 e'^T M e' + 1/2 kp e^T M e  [J-like],
//   V' = -kd |z2 - z_r2|^2 = -kd e'^T M e'
// certified when the controller's model is the robot's.
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <random>

#include "arm/model/dynamics.hpp"
#include "law_support.hpp"

namespace arm::controller::detail {
namespace {

using Christoffel = std::vector<Eigen::MatrixXd>;  // G[k](i, j) = Gamma^k_ij

constexpr double kStep = 1e-4;  // [rad] finite-difference step

Christoffel christoffel(const model::Model& m, model::Data& d, const Eigen::VectorXd& q) {
  const int n = m.dof();
  std::vector<Eigen::MatrixXd> dm(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp[i] += kStep;
    qm[i] -= kStep;
    const Eigen::MatrixXd mp = model::mass_matrix(m, d, qp);
    dm[static_cast<std::size_t>(i)] = (mp - model::mass_matrix(m, d, qm)) / (2.0 * kStep);
  }
  const Eigen::MatrixXd m_inv = model::mass_matrix(m, d, q).inverse();
  Christoffel g(static_cast<std::size_t>(n), Eigen::MatrixXd::Zero(n, n));
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        double s = 0.0;
        for (int l = 0; l < n; ++l) {
          const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j),
                     ul = static_cast<std::size_t>(l);
          s += m_inv(k, l) * (dm[ui](l, j) + dm[uj](l, i) - dm[ul](i, j));
        }
        g[static_cast<std::size_t>(k)](i, j) = 0.5 * s;
      }
    }
  }
  return g;
}

struct Curvature {
  double largest = 0.0;  ///< max |R^l_ijk|
  double scale = 0.0;    ///< max of the |dGamma| and |Gamma Gamma| terms
  int l = 0, i = 0, j = 0, k = 0;
};

// R^l_ijk = d_j G^l_ik - d_k G^l_ij + G^l_jm G^m_ik - G^l_km G^m_ij.
Curvature riemann(const model::Model& m, model::Data& d, const Eigen::VectorXd& q) {
  const int n = m.dof();
  const auto u = [](int x) { return static_cast<std::size_t>(x); };
  const Christoffel g = christoffel(m, d, q);
  std::vector<Christoffel> dg(u(n));  // dg[j][l](i, k) = d_j Gamma^l_ik
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp[j] += kStep;
    qm[j] -= kStep;
    const Christoffel gp = christoffel(m, d, qp), gm = christoffel(m, d, qm);
    dg[u(j)].resize(u(n));
    for (int l = 0; l < n; ++l) dg[u(j)][u(l)] = (gp[u(l)] - gm[u(l)]) / (2.0 * kStep);
  }
  Curvature c;
  for (int l = 0; l < n; ++l) {
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) {
          const double a = dg[u(j)][u(l)](i, k), b = dg[u(k)][u(l)](i, j);
          double quad = 0.0, quad_size = 0.0;
          for (int s = 0; s < n; ++s) {
            const double p1 = g[u(l)](j, s) * g[u(s)](i, k), p2 = g[u(l)](k, s) * g[u(s)](i, j);
            quad += p1 - p2;
            quad_size = std::max({quad_size, std::abs(p1), std::abs(p2)});
          }
          const double r = a - b + quad;
          c.scale = std::max({c.scale, std::abs(a), std::abs(b), quad_size});
          if (std::abs(r) > c.largest) c = {std::abs(r), c.scale, l, i, j, k};
        }
      }
    }
  }
  return c;
}

class InertiaSquareRoot final : public ControlLaw {
 public:
  std::string name() const override { return "inertia_square_root"; }
  std::string description() const override {
    return "computed torque in inertia square-root coordinates (flat inertia metric only)";
  }
  std::string equation() const override { return "eq. 33 (sec. 5.2.2)"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "1/s^2", ParameterShape::kScalar, 0.0, 1e8, true, 100.0,
             "position gain in z coordinates (w_n^2)"},
            {"kd", "1/s", ParameterShape::kScalar, 0.0, 1e4, true, 20.0,
             "velocity gain in z coordinates (2 zeta w_n)"}};
  }

 protected:
  ConfigureResult on_configure() override {
    const model::Model& m = context().model;
    std::mt19937 rng(33);
    for (int s = 0; s < 4; ++s) {
      Eigen::VectorXd q(m.dof());
      for (int i = 0; i < m.dof(); ++i) {
        const auto& jt = m.bodies[i].joint;
        q[i] =
            std::uniform_real_distribution<double>(std::max(jt.lower, -std::numbers::pi) + 0.1,
                                                   std::min(jt.upper, std::numbers::pi) - 0.1)(rng);
      }
      const Curvature c = riemann(m, data(), q);
      if (c.largest > 1e-5 * c.scale + 1e-5) {
        return {false, fmt::format("law 'inertia_square_root' needs a flat inertia metric: robot "
                                   "'{}' has Riemann curvature R^{}_{}{}{} = {:.3g} (terms of size "
                                   "{:.3g}) at q = {} rad, so no h with Dh^T N = M exists",
                                   m.name, c.l + 1, c.i + 1, c.j + 1, c.k + 1, c.largest, c.scale,
                                   format_vector(q))};
      }
    }
    model::Data& d = data();
    const Eigen::MatrixXd m0 = model::mass_matrix(m, d, Eigen::VectorXd::Zero(m.dof()));
    if (auto why = not_lti_reason(m, d); why && why->find("inertia") != std::string::npos) {
      return {false, fmt::format("law 'inertia_square_root': the metric of robot '{}' is flat but "
                                 "not constant ({}); building h for it is not implemented",
                                 m.name, *why)};
    }
    n_ = m0.llt().matrixL();
    kp_ = parameters().scalar("kp");
    kd_ = parameters().scalar("kd");
    mismatch_ = dynamics_differ_over_range(context());
    return {};
  }
  void on_robot_model() override { mismatch_ = dynamics_differ_over_range(context()); }
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const Eigen::MatrixXd nt = n_.transpose();
    const Eigen::VectorXd z1 = nt * s.q, z2 = nt * s.qd;
    const Eigen::VectorXd zr1 = nt * r.q, zr2 = nt * reference_velocity(r, n);
    const Eigen::VectorXd zr_dd = nt * reference_acceleration(r, n);
    const Eigen::VectorXd v = zr_dd - kd_ * (z2 - zr2) - kp_ * (z1 - zr1);
    return n_ * v + model::gravity(context().model, data(), s.q);
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    const int n = context().model.dof();
    const Eigen::MatrixXd nt = n_.transpose();
    const Eigen::VectorXd dz1 = nt * (s.q - r.q), dz2 = nt * (s.qd - reference_velocity(r, n));
    LyapunovReport out;
    out.equation = "eq. 30/33: V = 1/2 |z2 - z_r2|^2 + 1/2 kp |z1 - z_r1|^2";
    out.value = 0.5 * dz2.squaredNorm() + 0.5 * kp_ * dz1.squaredNorm();
    out.derivative = -kd_ * dz2.squaredNorm();
    if (mismatch_) {
      out.reason =
          "no certificate: the coordinates linearise exactly only with the robot's "
          "model; " +
          *mismatch_;
    } else {
      out.certified = true;
    }
    return out;
  }

 private:
  Eigen::MatrixXd n_;
  double kp_ = 0.0, kd_ = 0.0;
  std::optional<std::string> mismatch_;
};

}  // namespace

std::unique_ptr<ControlLaw> make_inertia_square_root() {
  return std::make_unique<InertiaSquareRoot>();
}

}  // namespace arm::controller::detail
