#include "law_support.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "arm/model/dynamics.hpp"

namespace arm::controller::detail {

namespace {

// Reproducible random configurations inside the joint limits (infinite limits clamped to [-pi,
// pi]), plus q = 0. 16 samples: enough to see any gravity torque or configuration-dependent inertia
// of a real arm (both are trigonometric in q and vanish only on a measure-zero set).
std::vector<Eigen::VectorXd> sample_configurations(const model::Model& model, int count = 16) {
  std::mt19937 rng(19870401);
  std::vector<Eigen::VectorXd> out{Eigen::VectorXd::Zero(model.dof())};
  for (int s = 0; s < count; ++s) {
    Eigen::VectorXd q(model.dof());
    for (int i = 0; i < model.dof(); ++i) {
      const auto& j = model.bodies[i].joint;
      const double lo = std::max(j.lower, -std::numbers::pi);
      const double hi = std::min(j.upper, std::numbers::pi);
      q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    out.push_back(q);
  }
  return out;
}

// A torque counts as zero below this [N m]: rounding of the RNEA on arms of a few kg and m.
constexpr double kTorqueZero = 1e-9;

}  // namespace

Eigen::VectorXd reference_velocity(const Reference& reference, int dof) {
  return reference.qd.size() == 0 ? Eigen::VectorXd::Zero(dof) : reference.qd;
}

Eigen::VectorXd reference_acceleration(const Reference& reference, int dof) {
  return reference.qdd.size() == 0 ? Eigen::VectorXd::Zero(dof) : reference.qdd;
}

bool is_set_point(const Reference& reference) {
  return (reference.qd.size() == 0 || reference.qd.isZero(0.0)) &&
         (reference.qdd.size() == 0 || reference.qdd.isZero(0.0));
}

std::optional<std::string> gravity_reason(const model::Model& model, model::Data& data) {
  for (const auto& q : sample_configurations(model)) {
    const Eigen::VectorXd& k = model::gravity(model, data, q);
    if (k.cwiseAbs().maxCoeff() > kTorqueZero) {
      return fmt::format("robot '{}' has a gravity torque k(q) = {} N m at q = {} rad", model.name,
                         format_vector(k), format_vector(q));
    }
  }
  return std::nullopt;
}

std::optional<std::string> not_lti_reason(const model::Model& model, model::Data& data) {
  if (auto g = gravity_reason(model, data)) return g;
  const auto qs = sample_configurations(model);
  const Eigen::MatrixXd m0 = model::mass_matrix(model, data, qs.front());
  for (const auto& q : qs) {
    const Eigen::MatrixXd& m = model::mass_matrix(model, data, q);
    // Relative to the largest entry: CRBA rounding is ~1e-15 of it.
    if ((m - m0).cwiseAbs().maxCoeff() > 1e-9 * m0.cwiseAbs().maxCoeff()) {
      return fmt::format(
          "robot '{}' has a configuration-dependent inertia M(q) (M at q = {} "
          "differs from M at q = 0 by {} kg m^2)",
          model.name, format_vector(q), (m - m0).cwiseAbs().maxCoeff());
    }
  }
  return std::nullopt;
}

namespace {

// The largest |a - b| and where, with the tolerance scale max |b|.
struct Worst {
  double excess = 0.0;  // difference over tolerance (> 1: they differ)
  double difference = 0.0;
  Eigen::VectorXd q;
  const char* what = "";
};

void compare(Worst& w, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double absolute,
             const Eigen::VectorXd& q, const char* what) {
  const double d = (a - b).cwiseAbs().maxCoeff();
  const double tol = absolute + kTorqueRelative * b.cwiseAbs().maxCoeff();
  if (d / tol > w.excess) w = {d / tol, d, q, what};
}

}  // namespace

std::optional<std::string> gravity_differs_over_range(const ControlContext& context) {
  if (!context.robot_model) return std::nullopt;
  const model::Model& robot = *context.robot_model;
  model::Data d(context.model), rd(robot);
  Worst w;
  for (const auto& q : sample_configurations(robot, kHypothesisSamples)) {
    compare(w, model::gravity(context.model, d, q), model::gravity(robot, rd, q), kTorqueAbsolute,
            q, "gravity torque");
  }
  if (w.excess <= 1.0) return std::nullopt;
  return fmt::format(
      "the controller's gravity torque k-hat(q) differs from the robot's k(q) by up to {:.4g} N m "
      "(at q = {} rad, over q = 0 and {} sampled configurations in the joint limits; tolerance "
      "{:g} N m + {:g} of |k|): gravity is not cancelled",
      w.difference, format_vector(w.q), kHypothesisSamples, kTorqueAbsolute, kTorqueRelative);
}

std::optional<std::string> dynamics_differ_over_range(const ControlContext& context) {
  if (!context.robot_model) return std::nullopt;
  const model::Model& robot = *context.robot_model;
  model::Data d(context.model), rd(robot);
  std::mt19937 rng(19870402);
  std::normal_distribution<double> normal;
  Worst w;
  for (const auto& q : sample_configurations(robot, kHypothesisSamples)) {
    Eigen::VectorXd u(q.size());
    for (Eigen::Index i = 0; i < u.size(); ++i) u[i] = normal(rng);
    u /= std::max(u.norm(), 1e-12);  // a unit joint velocity [rad/s]
    compare(w, model::mass_matrix(context.model, d, q), model::mass_matrix(robot, rd, q), 0.0, q,
            "inertia M(q) [kg m^2]");
    compare(w, model::gravity(context.model, d, q), model::gravity(robot, rd, q), kTorqueAbsolute,
            q, "gravity torque k(q) [N m]");
    compare(w, model::coriolis(context.model, d, q, u), model::coriolis(robot, rd, q, u),
            kTorqueAbsolute, q, "Coriolis term B(q, u) u at a unit velocity [N m]");
  }
  if (w.excess <= 1.0) return std::nullopt;
  return fmt::format(
      "the controller's model differs from the robot's: {} by up to {:.4g} at q = {} rad (over "
      "q = 0 and {} sampled configurations in the joint limits; tolerance {:g} relative, {:g} N m "
      "absolute)",
      w.what, w.difference, format_vector(w.q), kHypothesisSamples, kTorqueRelative,
      kTorqueAbsolute);
}

const model::Model& arm_model(const ControlContext& context) {
  return context.robot_model ? *context.robot_model : context.model;
}

std::string inertia_used(const ControlContext& context) {
  return context.robot_model ? "M of the robot model"
                             : "M-hat of the controller's model (no robot model given)";
}

std::string format_vector(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{:.4g}", i ? ", " : "", v[i]);
  return s + "]";
}

}  // namespace arm::controller::detail
