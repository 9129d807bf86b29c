#include "arm/controller/law_switch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace arm::controller {

double max_abs_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double m = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double d = std::abs(a[i] - b[i]);
    if (!std::isfinite(d)) return std::numeric_limits<double>::infinity();
    m = std::max(m, d);
  }
  return m;
}

namespace {

// Index of the joint with the largest |a - b| (for the refusal text).
Eigen::Index worst_joint(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  Eigen::Index worst = 0;
  (a - b).cwiseAbs().maxCoeff(&worst);
  return worst;
}

std::string jump_reason(const std::string& from, const std::string& to, const Eigen::VectorXd& a,
                        const Eigen::VectorXd& b, double jump, double bound, const char* where) {
  const Eigen::Index j = worst_joint(a, b);
  return fmt::format(
      "swap {} -> {} refused {}: torque jump {:.6g} N m at joint {} ({:.6g} -> {:.6g} N m) is "
      "above "
      "the bound {:.6g} N m; the running law keeps running",
      from, to, where, jump, j, a[j], b[j], bound);
}

}  // namespace

LawSwitch::LawSwitch(const Registry& registry, ControlContext context, double max_torque_jump)
    : registry_(registry), context_(std::move(context)), max_jump_(max_torque_jump) {
  if (!(max_torque_jump > 0.0)) {
    throw ControlError(fmt::format("max torque jump must be > 0 N m (+inf for no bound), got {}",
                                   max_torque_jump));
  }
}

SwitchResult LawSwitch::refuse(std::string reason, double jump) {
  ++num_refusals_;
  last_refusal_ = reason;
  SwitchResult r;
  r.accepted = false;
  r.reason = std::move(reason);
  r.torque_jump = jump;
  return r;
}

SwitchResult LawSwitch::build(const std::string& name, const ParameterValues& parameters,
                              const JointState& state, const Reference& reference, double bound,
                              std::unique_ptr<ControlLaw>& out) {
  if (!registry_.contains(name)) {
    std::string known;
    for (const auto& n : registry_.names()) known += (known.empty() ? "" : ", ") + n;
    return refuse(fmt::format("unknown law '{}'; known laws: {}", name, known));
  }
  std::unique_ptr<ControlLaw> law = registry_.create(name);
  const ConfigureResult c = law->configure(context_, parameters);
  if (!c.ok) return refuse(fmt::format("law '{}' refused: {}", name, c.reason));
  Eigen::VectorXd first;
  try {
    law->activate(state, reference);
    first = law->compute(state, reference);
  } catch (const std::exception& e) {
    return refuse(fmt::format("law '{}' cannot start from this state: {}", name, e.what()));
  }
  if (!first.allFinite()) {
    return refuse(fmt::format("law '{}' commands a non-finite torque at this state", name));
  }
  SwitchResult r;
  r.accepted = true;
  if (active_) {
    // The running law's command at this state: evaluated again if it is memoryless (a pure
    // function of state and reference), else the command it computed last.
    Eigen::VectorXd running = last_command_;
    if (!active_->has_memory()) {
      try {
        running = active_->compute(state, reference);
      } catch (const std::exception&) {
        running = last_command_;
      }
    }
    r.torque_jump = max_abs_difference(running, first);
    if (r.torque_jump > bound) {
      return refuse(jump_reason(active_->name(), name, running, first, r.torque_jump, bound,
                                "at the request"),
                    r.torque_jump);
    }
  }
  out = std::move(law);
  return r;
}

SwitchResult LawSwitch::request(const std::string& name, const ParameterValues& parameters,
                                const JointState& state, const Reference& reference,
                                std::optional<double> jump_bound) {
  const double bound = jump_bound.value_or(max_jump_);
  if (!(bound > 0.0)) {
    return refuse(fmt::format("swap to '{}' refused: its torque-jump bound must be > 0 N m, got {}",
                              name, bound));
  }
  std::unique_ptr<ControlLaw> candidate;
  SwitchResult r = build(name, parameters, state, reference, bound, candidate);
  if (r.accepted) {
    pending_ = std::move(candidate);
    pending_max_jump_ = bound;
  }
  return r;
}

SwitchResult LawSwitch::validate(const std::string& name, const ParameterValues& parameters,
                                 const JointState& state, const Reference& reference) {
  std::unique_ptr<ControlLaw> candidate;
  return build(name, parameters, state, reference, max_jump_, candidate);
}

void LawSwitch::update_robot_model(const model::Model& robot) {
  if (robot.dof() != context_.model.dof()) {
    throw ControlError(fmt::format("robot model with {} joints for a controller of {}", robot.dof(),
                                   context_.model.dof()));
  }
  context_.robot_model = robot;
  for (ControlLaw* law : {active_.get(), pending_.get()}) {
    if (law != nullptr) law->update_robot_model(robot);
  }
}

void LawSwitch::deactivate() {
  active_.reset();
  pending_.reset();
  last_command_.resize(0);
}

void LawSwitch::reactivate(const JointState& state, const Reference& reference) {
  if (active_) active_->activate(state, reference);
}

Eigen::VectorXd LawSwitch::compute(const JointState& state, const Reference& reference) {
  swapped_last_cycle_ = false;
  if (pending_) {
    std::unique_ptr<ControlLaw> candidate = std::move(pending_);
    Eigen::VectorXd next;
    try {
      next = candidate->compute(state, reference);
    } catch (const std::exception& e) {
      refuse(fmt::format("law '{}' failed at the cycle boundary: {}", candidate->name(), e.what()));
    }
    if (next.size() > 0 && !next.allFinite()) {
      refuse(fmt::format("law '{}' commands a non-finite torque at the cycle boundary",
                         candidate->name()));
      next.resize(0);
    }
    if (next.size() > 0) {
      if (!active_) {
        active_ = std::move(candidate);
        last_swap_jump_ = std::numeric_limits<double>::quiet_NaN();
        ++num_swaps_;
        swapped_last_cycle_ = true;
        last_command_ = next;
        return next;
      }
      Eigen::VectorXd old = active_->compute(state, reference);
      const double jump = max_abs_difference(old, next);
      if (jump <= pending_max_jump_) {
        active_ = std::move(candidate);
        last_swap_jump_ = jump;
        ++num_swaps_;
        swapped_last_cycle_ = true;
        last_command_ = next;
        return next;
      }
      refuse(jump_reason(active_->name(), candidate->name(), old, next, jump, pending_max_jump_,
                         "at the cycle boundary"),
             jump);
      last_command_ = old;
      return old;
    }
  }
  if (!active_) throw ControlError("no control law is active");
  last_command_ = active_->compute(state, reference);
  return last_command_;
}

}  // namespace arm::controller
