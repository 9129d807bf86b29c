// Hot-swap of control laws, with no bus: the controller node's selection logic as a pure class.
//
//   LawSwitch sw(default_registry(), context, /*max_torque_jump=*/5.0);   // [N m]
//   SwitchResult r = sw.request("computed_torque", {{"kp", {100.0}}}, state, reference);
//   if (!r.accepted) ... r.reason: unknown law, invalid parameter, robot cannot run it, or the
//                        torque jump (per joint, max |tau_new - tau_old|) is above the bound
//   tau = sw.compute(state, reference);   // each cycle; a pending candidate takes over here
//
// A request builds and configures a candidate off the loop, activates it from the given state and
// compares its first command with the running law's command at that state. On acceptance the
// candidate waits for the next cycle boundary (the next compute()), where the jump is checked
// again at the new state: the applied torque never jumps by more than the bound on a swap. With
// no law running, a request is accepted without the jump check (there is no command to match).
// A refused request leaves the running law running and its command unchanged.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "arm/controller/control_law.hpp"
#include "arm/controller/registry.hpp"

namespace arm::controller {

struct SwitchResult {
  bool accepted = false;
  std::string reason;  ///< why refused ("" when accepted)
  /// [N m] max over joints of |first command of the candidate - running law's command| at the
  /// request's state; NaN when not evaluated (refused earlier, or no law running).
  double torque_jump = std::numeric_limits<double>::quiet_NaN();
};

class LawSwitch {
 public:
  /// `max_torque_jump` [N m] > 0 (may be +inf: no bound). Throws ControlError otherwise.
  LawSwitch(const Registry& registry, ControlContext context, double max_torque_jump);

  /// Builds, configures and activates `name` from `state`; on success it becomes the pending law
  /// (a pending one not yet swapped in is replaced). Counts refusals. `jump_bound` [N m]
  /// (> 0, may be +inf) bounds this swap instead of the switch's bound, at the request and at the
  /// cycle boundary (the certificate guard's swap has a bound of its own).
  SwitchResult request(const std::string& name, const ParameterValues& parameters,
                       const JointState& state, const Reference& reference,
                       std::optional<double> jump_bound = std::nullopt);
  /// The same checks as request() without keeping the candidate (ACTION_VALIDATE_ONLY).
  SwitchResult validate(const std::string& name, const ParameterValues& parameters,
                        const JointState& state, const Reference& reference);
  /// Records a refusal decided outside the switch (e.g. a parameter update for another law).
  void note_refusal(std::string reason) { refuse(std::move(reason)); }
  /// Stops the active law and drops a pending one; has_active() is false afterwards.
  void deactivate();
  /// Re-activates the running law from `state` (after a gap in the states).
  void reactivate(const JointState& state, const Reference& reference);
  /// The robot changed (a payload the plant announced): the running, the pending and every law
  /// built later judge their certificates against `robot` (ControlLaw::update_robot_model); the
  /// commands do not change. Throws ControlError for a robot with another number of joints.
  void update_robot_model(const model::Model& robot);

  /// One cycle: swaps in the pending law if its command at `state` is within the bound (else
  /// refuses it, counted, and the running law's command is returned), then the active law's
  /// command. Throws ControlError if no law is active (see has_active()) or the law throws.
  Eigen::VectorXd compute(const JointState& state, const Reference& reference);

  [[nodiscard]] bool has_active() const { return active_ != nullptr; }
  [[nodiscard]] bool has_pending() const { return pending_ != nullptr; }
  /// The running law (nullptr if none).
  [[nodiscard]] ControlLaw* active() const { return active_.get(); }
  [[nodiscard]] std::string active_name() const { return active_ ? active_->name() : ""; }
  [[nodiscard]] std::string pending_name() const { return pending_ ? pending_->name() : ""; }
  [[nodiscard]] std::int64_t num_swaps() const { return num_swaps_; }
  [[nodiscard]] std::int64_t num_refusals() const { return num_refusals_; }
  [[nodiscard]] const std::string& last_refusal_reason() const { return last_refusal_; }
  /// [N m] jump measured at the boundary of the most recent swap (NaN if none, or if the swap
  /// started from no running law).
  [[nodiscard]] double last_swap_jump() const { return last_swap_jump_; }
  /// True if the most recent compute() swapped a law in.
  [[nodiscard]] bool swapped_last_cycle() const { return swapped_last_cycle_; }
  [[nodiscard]] double max_torque_jump() const { return max_jump_; }
  [[nodiscard]] const ControlContext& context() const { return context_; }

 private:
  SwitchResult build(const std::string& name, const ParameterValues& parameters,
                     const JointState& state, const Reference& reference, double bound,
                     std::unique_ptr<ControlLaw>& out);
  SwitchResult refuse(std::string reason, double jump = std::numeric_limits<double>::quiet_NaN());

  const Registry& registry_;
  ControlContext context_;
  std::unique_ptr<ControlLaw> active_;
  std::unique_ptr<ControlLaw> pending_;
  Eigen::VectorXd last_command_;  // the running law's most recent command
  std::string last_refusal_;
  double max_jump_;
  double pending_max_jump_ = 0.0;  // [N m] the bound of the pending law's swap
  double last_swap_jump_ = std::numeric_limits<double>::quiet_NaN();
  std::int64_t num_swaps_ = 0;
  std::int64_t num_refusals_ = 0;
  bool swapped_last_cycle_ = false;
};

/// max_i |a_i - b_i|, +inf if a non-finite entry or the sizes differ.
double max_abs_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

}  // namespace arm::controller
