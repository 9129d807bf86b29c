// Stall points of a task-encoding law (Koditschek (1987), sec. 4.2.2) as events. The gradient law's
// closed loop comes to rest at a critical point of eps~(q) = eps(g(q)): D_q eps~^T = Dg(q)^T D_y
// eps^T = 0. Away from the goal that is either
//   - a critical point of the objective itself (D_y eps ~ 0 at the tool point, or the forces on
//     the arm's points balance): a local minimum (or saddle) of eps~  -> kLocalMinimum;
//   - a kinematic singularity: D_y eps != 0 but it lies in ker Dg^T, which needs Dg(q) to lose
//     rank (its smallest singular value ~ 0)                          -> kSingularity;
// and, when the arm has stopped while the gradient is not small (a joint at its stop, a saturated
// or stuck joint: something outside the law holds it), the objective simply stops decreasing
//                                                                      -> kNoProgress.
// The detector is pure (no bus): fed one sample per cycle, it returns an event once per stall,
// after the conditions have held for `dwell_time`, and arms again when the arm moves off or the
// objective changes (reset()).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "arm/task/objective.hpp"

namespace arm::controller {

struct StallOptions {
  double velocity_threshold = 0.01;       ///< [rad/s] |q'| below this counts as at rest
  double gradient_threshold = 0.05;       ///< [N m] |D_q eps~| below this: a critical point
  double task_gradient_threshold = 0.05;  ///< [N] |D_y eps| above this: the task pulls on
  double sigma_threshold = 0.02;          ///< [m/rad] sigma_min(Dg) below this: singular
  double goal_tolerance = 0.01;           ///< [m | rad] goal error below this: at the goal
  double dwell_time = 0.2;                ///< [s] how long the conditions must hold
};

/// Why the options cannot be used (a threshold <= 0 or not finite), or nullopt.
std::optional<std::string> stall_options_problem(const StallOptions& options);

enum class StallReason { kLocalMinimum = 1, kSingularity = 2, kNoProgress = 3 };

struct StallEvent {
  StallReason reason = StallReason::kLocalMinimum;
  std::string text;    ///< the classification and the thresholds that fired
  double dwell = 0.0;  ///< [s] how long the conditions held
  double objective_value = 0.0, gradient_norm = 0.0, task_gradient_norm = 0.0, velocity_norm = 0.0,
         sigma_min = 0.0, goal_error = 0.0;
};

/// Smallest of the min(3, n) singular values of a 3 x n Jacobian, without allocating.
double smallest_singular_value(const Eigen::MatrixXd& jacobian);

class StallDetector {
 public:
  explicit StallDetector(StallOptions options = {}) : options_(options) {}

  /// One sample: the state time [s], the joint velocity and the objective evaluated at q.
  /// Returns the event on the cycle the stall is declared (once per stall).
  std::optional<StallEvent> update(double time, const Eigen::VectorXd& qd,
                                   const task::ObjectiveData& evaluation);
  /// Forget the current candidate and arm again (a new objective, a swap, a reset).
  void reset();
  [[nodiscard]] const StallOptions& options() const { return options_; }
  /// A stall was reported and the arm has not moved away since (re-send it while this holds).
  [[nodiscard]] bool reported() const { return phase_ == Phase::kReported; }

 private:
  enum class Phase { kMoving, kCandidate, kReported };
  StallOptions options_;
  Phase phase_ = Phase::kMoving;
  StallReason candidate_ = StallReason::kLocalMinimum;
  double since_ = 0.0;
};

}  // namespace arm::controller
