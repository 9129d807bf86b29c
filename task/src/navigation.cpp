// check_navigation(): is the TERM_NAVIGATION term a navigation function (Rimon and Koditschek
// 1992, IEEE TRA 8(5)): a Morse function on the free space, uniformly maximal on its boundary,
// with the goal as its only minimum?
//
// Rimon and Koditschek prove that on a valid sphere world (obstacle balls inside the
// workspace ball, pairwise disjoint closures, goal in the free space) there is a kappa_0 such
// that phi_kappa is a navigation function for every kappa >= kappa_0. Their kappa_0 is
// constructive but given through a chain of worst-case estimates, not a closed form we could
// check here; so this file computes a sufficient kappa NUMERICALLY: the smallest kappa on the
// doubling schedule 1, 2, 4, ..., 1024 for which gradient descent from a dense set of free
// starts finds no local minimum other than the goal (and then confirms the term's own kappa
// the same way). When the goal, the workspace centre and the obstacle centres span one plane,
// the search also runs in that plane (see symmetry_plane()). Saddles are not searched for: every
// navigation function on a world with obstacles has them (one per obstacle, by Morse theory), and
// descent from generic starts does not stop at them. This is a search, not a proof.
//
// The search (saddle-free Newton descent, see descend()) runs on f = kappa log gamma - log beta,
// which has the same critical points and minima as phi (phi^kappa = x / (1 + x) with x = exp(f), an
// increasing map) but none of phi's flatness near the boundary at large kappa: f -> +inf on the
// boundary, -inf at the goal.
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <vector>

#include "arm/task/objective.hpp"

namespace arm::task {
namespace {

struct Ball {
  Eigen::Vector3d centre;
  double radius = 0.0;
};

struct SphereWorld {
  Ball workspace;
  std::vector<Ball> obstacles;
  Eigen::Vector3d goal;
};

// log beta, its gradient and Hessian; false outside the free space.
bool log_beta(const SphereWorld& w, const Eigen::Vector3d& y, double& value, Eigen::Vector3d& grad,
              Eigen::Matrix3d& hess) {
  const Eigen::Matrix3d eye = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d d0 = y - w.workspace.centre;
  const double b0 = w.workspace.radius * w.workspace.radius - d0.squaredNorm();
  if (!(b0 > 0.0)) return false;
  value = std::log(b0);
  grad = -2.0 * d0 / b0;
  hess = -2.0 * eye / b0 - 4.0 * d0 * d0.transpose() / (b0 * b0);
  for (const Ball& o : w.obstacles) {
    const Eigen::Vector3d d = y - o.centre;
    const double bj = d.squaredNorm() - o.radius * o.radius;
    if (!(bj > 0.0)) return false;
    value += std::log(bj);
    grad += 2.0 * d / bj;
    hess += 2.0 * eye / bj - 4.0 * d * d.transpose() / (bj * bj);
  }
  return true;
}

// f = kappa log gamma - log beta with gradient and Hessian; false outside the free space or at
// the goal.
bool log_potential(const SphereWorld& w, double kappa, const Eigen::Vector3d& y, double& value,
                   Eigen::Vector3d& grad, Eigen::Matrix3d& hess) {
  double lb = 0.0;
  Eigen::Vector3d glb;
  Eigen::Matrix3d hlb;
  if (!log_beta(w, y, lb, glb, hlb)) return false;
  const Eigen::Vector3d e = y - w.goal;
  const double gamma = e.squaredNorm();
  if (!(gamma > 0.0)) return false;
  value = kappa * std::log(gamma) - lb;
  grad = (2.0 * kappa / gamma) * e - glb;
  hess = kappa * (2.0 * Eigen::Matrix3d::Identity() / gamma -
                  4.0 * e * e.transpose() / (gamma * gamma)) -
         hlb;
  return true;
}

enum class Descent { kGoal, kMinimum, kUndecided };

// Saddle-free Newton descent on f (direction -V |Lambda|^-1 V^T grad, eigenvalues floored),
// which neither stops at saddles nor crawls along the narrow valleys f has near obstacles at
// large kappa, with a backtracking line search that keeps f decreasing and the point free;
// steps at most 0.05 r0 so a descent cannot jump over a basin. Where no step decreases f (or the
// Newton step is below 1e-12 r0): a local minimum if the Hessian is positive definite there;
// at a saddle it is pushed off by 1e-3 r0 along the negative curvature and goes on. No decrease
// either way, or the iteration budget running out, is undecided (the caller counts it as a
// failure: conservative).
template <int D>
Descent descend(const SphereWorld& w, double kappa, const Eigen::Matrix<double, 3, D>& basis,
                Eigen::Vector3d y, Eigen::Vector3d& end) {
  using VecD = Eigen::Matrix<double, D, 1>;
  using MatD = Eigen::Matrix<double, D, D>;
  const double r0 = w.workspace.radius;
  const double goal_tol = 1e-6 * r0;
  double f = 0.0;
  Eigen::Vector3d g3;
  Eigen::Matrix3d h3;
  end = y;
  if (!log_potential(w, kappa, y, f, g3, h3)) return Descent::kGoal;
  VecD g = basis.transpose() * g3;
  MatD h = basis.transpose() * h3 * basis;
  for (int it = 0; it < 300; ++it) {
    if ((y - w.goal).norm() < goal_tol) {
      end = y;
      return Descent::kGoal;
    }
    const Eigen::SelfAdjointEigenSolver<MatD> eig(h);
    const VecD& lambda = eig.eigenvalues();
    const double floor = 1e-8 * std::max(1.0, lambda.cwiseAbs().maxCoeff());
    VecD step_d = VecD::Zero();
    for (int i = 0; i < D; ++i) {
      const VecD v = eig.eigenvectors().col(i);
      step_d -= v * (v.dot(g) / std::max(std::abs(lambda[i]), floor));
    }
    Eigen::Vector3d step = basis * step_d;
    if (step.norm() < 1e-12 * r0 && lambda[0] > 0.0) {
      end = y;
      return Descent::kMinimum;
    }
    if (step.norm() > 0.05 * r0) step *= 0.05 * r0 / step.norm();
    bool moved = false;
    double ft = 0.0;
    Eigen::Vector3d gt;
    Eigen::Matrix3d ht;
    for (double t = 1.0; t > 1e-12 && !moved; t *= 0.5) {
      const Eigen::Vector3d trial = y + t * step;
      if ((trial - w.goal).norm() < goal_tol) {
        end = trial;
        return Descent::kGoal;
      }
      if (log_potential(w, kappa, trial, ft, gt, ht) && ft < f) {
        y = trial;
        moved = true;
      }
    }
    if (!moved && lambda[0] > 0.0) {
      // No decrease along a descent direction and positive curvature: a local minimum at
      // round-off resolution.
      end = y;
      return Descent::kMinimum;
    }
    // At (or numerically at) a saddle: push off along the negative curvature, either side.
    for (const double side : {1.0, -1.0}) {
      if (moved) break;
      const Eigen::Vector3d trial = y + side * 1e-3 * r0 * (basis * eig.eigenvectors().col(0));
      if (log_potential(w, kappa, trial, ft, gt, ht) && ft < f) {
        y = trial;
        moved = true;
      }
    }
    if (!moved) {
      end = y;
      return Descent::kUndecided;
    }
    f = ft;
    g = basis.transpose() * gt;
    h = basis.transpose() * ht * basis;
  }
  end = y;
  return Descent::kUndecided;
}

bool in_free_space(const SphereWorld& w, const Eigen::Vector3d& y) {
  double v = 0.0;
  Eigen::Vector3d g;
  Eigen::Matrix3d h;
  return log_beta(w, y, v, g, h);
}

// Starts: a 9^3 grid over the workspace ball's cube, and two shells of 14 directions about
// every obstacle (spurious minima of small kappa sit just behind obstacles, seen from the goal).
std::vector<Eigen::Vector3d> starts(const SphereWorld& w) {
  std::vector<Eigen::Vector3d> out;
  const int n = 9;
  const double r0 = w.workspace.radius;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        // Offsets of a few percent of a cell keep the grid off symmetry planes of the world
        // (starts on a saddle's stable manifold waste a descent).
        const Eigen::Vector3d u(-1.0 + (2.0 * i + 1.037) / n, -1.0 + (2.0 * j + 0.971) / n,
                                -1.0 + (2.0 * k + 1.023) / n);
        const Eigen::Vector3d y = w.workspace.centre + r0 * u;
        if (in_free_space(w, y)) out.push_back(y);
      }
    }
  }
  std::vector<Eigen::Vector3d> dirs;
  for (int a = 0; a < 3; ++a) {
    for (const double s : {-1.0, 1.0}) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[a] = s;
      dirs.push_back(d);
    }
  }
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      for (const double sz : {-1.0, 1.0}) dirs.push_back(Eigen::Vector3d(sx, sy, sz).normalized());
    }
  }
  for (Eigen::Vector3d& d : dirs) d = (d + Eigen::Vector3d(0.031, -0.017, 0.023)).normalized();
  for (const Ball& o : w.obstacles) {
    for (const double scale : {1.05, 1.3}) {
      for (const Eigen::Vector3d& d : dirs) {
        const Eigen::Vector3d y = o.centre + scale * o.radius * d;
        if (in_free_space(w, y)) out.push_back(y);
      }
    }
  }
  return out;
}

// The plane through the goal, the workspace centre and every obstacle centre, if there is
// exactly one (coplanar, not collinear). The world is mirror-symmetric about it, so the
// gradient flow leaves it invariant, and an arm whose tool point moves in it (planar_2link)
// sees the restriction of phi to it, whose minima are not always minima in R^3 (a saddle of
// phi in R^3 whose one descending direction is normal to the plane is a minimum in the plane).
bool symmetry_plane(const SphereWorld& w, Eigen::Matrix<double, 3, 2>& basis) {
  std::vector<Eigen::Vector3d> p = {w.goal, w.workspace.centre};
  for (const Ball& o : w.obstacles) p.push_back(o.centre);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : p) mean += x;
  mean /= static_cast<double>(p.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& x : p) cov += (x - mean) * (x - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const double r0 = w.workspace.radius;
  const bool planar = std::sqrt(std::max(eig.eigenvalues()[0], 0.0)) < 1e-9 * r0;
  const bool collinear = std::sqrt(std::max(eig.eigenvalues()[1], 0.0)) < 1e-6 * r0;
  if (!planar || collinear) return false;  // collinear: axisymmetric, the R^3 search covers it
  basis.col(0) = eig.eigenvectors().col(1);
  basis.col(1) = eig.eigenvectors().col(2);
  return true;
}

// Starts in the plane: a 15^2 grid over the workspace disc's square and two shells of 12
// directions about every obstacle.
std::vector<Eigen::Vector3d> plane_starts(const SphereWorld& w,
                                          const Eigen::Matrix<double, 3, 2>& basis) {
  std::vector<Eigen::Vector3d> out;
  const int n = 15;
  const double r0 = w.workspace.radius;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d u(-1.0 + (2.0 * i + 1.037) / n, -1.0 + (2.0 * j + 0.971) / n);
      const Eigen::Vector3d y = w.workspace.centre + r0 * (basis * u);
      if (in_free_space(w, y)) out.push_back(y);
    }
  }
  for (const Ball& o : w.obstacles) {
    for (const double scale : {1.05, 1.3}) {
      for (int k = 0; k < 12; ++k) {
        const double a = (k + 0.017) * M_PI / 6.0;
        const Eigen::Vector3d y =
            o.centre + scale * o.radius * (basis * Eigen::Vector2d(std::cos(a), std::sin(a)));
        if (in_free_space(w, y)) out.push_back(y);
      }
    }
  }
  return out;
}

struct Search {
  std::vector<Eigen::Vector3d> space;  ///< starts in R^3
  bool has_plane = false;
  Eigen::Matrix<double, 3, 2> plane;
  std::vector<Eigen::Vector3d> in_plane;  ///< starts in the symmetry plane
  [[nodiscard]] std::size_t size() const { return space.size() + in_plane.size(); }
};

// True (and `where`) if some start's descent ends anywhere but the goal.
bool spurious_minimum(const SphereWorld& w, double kappa, const Search& s, Eigen::Vector3d& where) {
  const Eigen::Matrix3d eye = Eigen::Matrix3d::Identity();
  for (const Eigen::Vector3d& y0 : s.space) {
    Eigen::Vector3d end;
    if (descend<3>(w, kappa, eye, y0, end) != Descent::kGoal) {
      where = end;
      return true;
    }
  }
  for (const Eigen::Vector3d& y0 : s.in_plane) {
    Eigen::Vector3d end;
    if (descend<2>(w, kappa, s.plane, y0, end) != Descent::kGoal) {
      where = end;
      return true;
    }
  }
  return false;
}

std::string obstacle_name(const Objective& objective, std::size_t j) {
  const Obstacle& o = objective.obstacles[j];
  return o.name.empty() ? fmt::format("obstacle {} (id {})", j, o.id)
                        : fmt::format("obstacle {} (id {}, {})", j, o.id, o.name);
}

}  // namespace

NavigationCheck check_navigation(const Objective& objective, const model::Model& model) {
  NavigationCheck out;
  out.kappa_sufficient = std::numeric_limits<double>::quiet_NaN();
  try {
    validate(objective, model);
  } catch (const ObjectiveError& e) {
    out.reason = fmt::format("invalid objective: {}", e.what());
    return out;
  }
  std::size_t nav = objective.terms.size();
  for (std::size_t t = 0; t < objective.terms.size() && nav == objective.terms.size(); ++t) {
    if (objective.terms[t].kind == TermKind::kNavigation) nav = t;
  }
  if (nav == objective.terms.size()) {
    out.reason = "the objective has no navigation term";
    return out;
  }
  const Term& term = objective.terms[nav];
  out.kappa = term.params[0];

  SphereWorld w;
  w.workspace = {Eigen::Vector3d(term.params[2], term.params[3], term.params[4]), term.params[1]};
  w.goal = objective.goal_position;
  for (const Obstacle& o : objective.obstacles) {
    w.obstacles.push_back({o.pose.translation(), bounding_radius(o)});
  }
  const Ball& ws = w.workspace;
  for (std::size_t j = 0; j < w.obstacles.size(); ++j) {
    const Ball& b = w.obstacles[j];
    const double reach = (b.centre - ws.centre).norm() + b.radius;
    if (!(reach < ws.radius)) {
      out.reason = fmt::format(
          "not a sphere world: {}'s bounding sphere (radius {:.4g} m) is not inside the "
          "workspace sphere: |c_j - c0| + r_j = {:.4g} m >= r0 = {:.4g} m",
          obstacle_name(objective, j), b.radius, reach, ws.radius);
      return out;
    }
    for (std::size_t i = 0; i < j; ++i) {
      const Ball& a = w.obstacles[i];
      const double gap = (a.centre - b.centre).norm();
      if (!(gap > a.radius + b.radius)) {
        out.reason = fmt::format(
            "not a sphere world: the bounding spheres of {} and {} overlap: centre distance "
            "{:.4g} m <= r_i + r_j = {:.4g} m",
            obstacle_name(objective, i), obstacle_name(objective, j), gap, a.radius + b.radius);
        return out;
      }
    }
  }
  const double goal_r = (w.goal - ws.centre).norm();
  if (!(goal_r < ws.radius)) {
    out.reason = fmt::format(
        "the goal is not inside the workspace sphere: |y_d - c0| = {:.4g} m "
        ">= r0 = {:.4g} m",
        goal_r, ws.radius);
    return out;
  }
  for (std::size_t j = 0; j < w.obstacles.size(); ++j) {
    const double d = (w.goal - w.obstacles[j].centre).norm();
    if (!(d > w.obstacles[j].radius)) {
      out.reason = fmt::format(
          "the goal is not free: it lies in {}'s bounding sphere ({:.4g} m "
          "from its centre, radius {:.4g} m)",
          obstacle_name(objective, j), d, w.obstacles[j].radius);
      return out;
    }
  }

  Search s;
  s.space = starts(w);
  s.has_plane = symmetry_plane(w, s.plane);
  if (s.has_plane) s.in_plane = plane_starts(w, s.plane);
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  for (int e = 0; e <= 10; ++e) {
    const double k = std::ldexp(1.0, e);  // 1, 2, 4, ..., 1024
    if (!spurious_minimum(w, k, s, where)) {
      out.kappa_sufficient = k;
      break;
    }
  }
  const std::string method = fmt::format(
      "numerical: smallest kappa on the schedule 1, 2, 4, ..., 1024 for which gradient descent "
      "from {} free starts{} found no local minimum but the goal; a search, not a proof",
      s.size(), s.has_plane ? " (in R^3 and in the plane of the goal and centres)" : "");
  if (std::isnan(out.kappa_sufficient)) {
    out.reason = fmt::format(
        "no kappa up to 1024 passed the search ({}); last stall at ({:.4g}, "
        "{:.4g}, {:.4g})",
        method, where.x(), where.y(), where.z());
    return out;
  }
  if (out.kappa < out.kappa_sufficient) {
    out.reason = fmt::format("kappa = {:.4g} < kappa_sufficient = {:.4g} ({})", out.kappa,
                             out.kappa_sufficient, method);
    return out;
  }
  if (out.kappa != out.kappa_sufficient && spurious_minimum(w, out.kappa, s, where)) {
    out.reason = fmt::format(
        "kappa = {:.4g} >= kappa_sufficient = {:.4g}, but at kappa = {:.4g} "
        "the search stalled at ({:.4g}, {:.4g}, {:.4g})",
        out.kappa, out.kappa_sufficient, out.kappa, where.x(), where.y(), where.z());
    return out;
  }
  for (std::size_t t = 0; t < objective.terms.size(); ++t) {
    const Term& other = objective.terms[t];
    if (t != nav && other.weight > 0.0) {
      out.reason = fmt::format(
          "the sphere world is valid and kappa = {:.4g} >= kappa_sufficient = {:.4g} ({}), but "
          "term {} ({}, kind {}) is summed with the navigation function: the guarantee is for "
          "phi alone",
          out.kappa, out.kappa_sufficient, method, t, other.label, term_kind_name(other.kind));
      return out;
    }
  }
  out.guaranteed = true;
  out.reason = fmt::format(
      "valid sphere world ({} obstacles as bounding spheres inside the workspace sphere, "
      "pairwise disjoint, goal free) and kappa = {:.4g} >= kappa_sufficient = {:.4g} ({}); for "
      "the arm it also needs Dg(q) of full rank along the way",
      w.obstacles.size(), out.kappa, out.kappa_sufficient, method);
  return out;
}

}  // namespace arm::task
