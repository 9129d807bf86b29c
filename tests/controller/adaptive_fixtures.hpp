// Shared by the adaptive-law tests: a closed loop that also records the law's parameter
// estimate each cycle, models with wrong inertial parameters, and reference trajectories.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "arm/controller/control_law.hpp"
#include "arm/model/parameters.hpp"
#include "arm/plant/plant.hpp"
#include "closed_loop.hpp"

namespace arm::controller::testing {

struct AdaptiveTrace {
  Trace loop;
  std::vector<ParameterEstimate> estimate;  ///< after each compute()
};

/// run_closed_loop, recording parameter_estimate() after every command.
inline AdaptiveTrace run_adaptive(plant::Plant& plant, ControlLaw& law,
                                  const ReferenceAt& reference, double duration) {
  AdaptiveTrace out;
  const double t0 = plant.time();
  const auto steps = static_cast<long>(std::llround(duration / plant.dt()));
  for (long k = 0; k <= steps; ++k) {
    const plant::Measurement& y = plant.measurement();
    const double t = plant.time() - t0;
    const JointState state{t, y.q, y.qd};
    const Reference r = reference(t);
    if (k == 0) law.activate(state, r);
    const Eigen::VectorXd tau = law.compute(state, r);
    out.loop.t.push_back(t);
    out.loop.q.push_back(y.q);
    out.loop.qd.push_back(y.qd);
    out.loop.tau.push_back(tau);
    out.loop.error.push_back(y.q - r.q);
    out.loop.lyapunov.push_back(law.lyapunov(state, r));
    out.estimate.push_back(*law.parameter_estimate());
    if (k < steps) plant.step({plant::InputMode::kTorque, tau});
  }
  return out;
}

/// A sum of sines per joint about q0: q_d = q0 + sum_k a_k sin(w_k t + j), with q_d', q_d''.
inline ReferenceAt sines(const Eigen::VectorXd& q0, const std::vector<double>& amplitude,
                         const std::vector<double>& frequency) {
  return [=](double t) {
    const auto n = q0.size();
    Reference r{q0, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), {}, {}};
    for (Eigen::Index j = 0; j < n; ++j) {
      for (std::size_t k = 0; k < amplitude.size(); ++k) {
        const double w = frequency[k] * (1.0 + 0.13 * static_cast<double>(j));
        const double ph = static_cast<double>(j);
        r.q[j] += amplitude[k] * std::sin(w * t + ph) - amplitude[k] * std::sin(ph);
        r.qd[j] += amplitude[k] * w * std::cos(w * t + ph);
        r.qdd[j] -= amplitude[k] * w * w * std::sin(w * t + ph);
      }
    }
    return r;
  };
}

/// The model with body `body`'s ten inertial parameters scaled by `factor` (>= 0).
inline model::Model with_body_scaled(const model::Model& m, int body, double factor) {
  Eigen::VectorXd p = model::parameters(m);
  p.segment(body * model::kParametersPerBody, model::kParametersPerBody) *= factor;
  return model::with_parameters(m, p);
}

/// The model with a point mass `mass` [kg] at `com` [m] (body frame) added to body `body`
/// (model::with_point_mass, which the plant's runtime payload uses too).
inline model::Model with_point_mass(const model::Model& m, int body, double mass,
                                    const Eigen::Vector3d& com) {
  return model::with_point_mass(m, body, mass, com);
}

/// The diagonal of the adaptation rate Gamma of the inertial laws, as documented
/// (adaptive_support.hpp): gamma diag(scale^2), scale_i = |p0_i| + the mean |p0| over the entries
/// of its kind (mass; first moments; inertias) of all bodies. Written out here independently.
inline Eigen::VectorXd documented_gamma(const Eigen::VectorXd& p0, double gamma) {
  const auto kind = [](Eigen::Index i) {
    const Eigen::Index k = i % model::kParametersPerBody;
    return k == 0 ? 0 : (k < 4 ? 1 : 2);
  };
  Eigen::VectorXd out(p0.size());
  for (int c = 0; c < 3; ++c) {
    double sum = 0.0;
    int count = 0;
    for (Eigen::Index i = 0; i < p0.size(); ++i) {
      if (kind(i) == c) {
        sum += std::abs(p0[i]);
        ++count;
      }
    }
    for (Eigen::Index i = 0; i < p0.size(); ++i) {
      if (kind(i) == c) out[i] = gamma * std::pow(std::abs(p0[i]) + sum / count, 2);
    }
  }
  return out;
}

}  // namespace arm::controller::testing
