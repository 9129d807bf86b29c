// The controller's task-objective input (<prefix>/ARM_OBJECTIVE): raw-buffer checks, decode,
// conversion and validation against the robot (planner/io), and task_objective_t's version rule:
// the same (sender_id, objective_id) with a higher version revises the objective, a lower or
// equal version is a re-send and is ignored, a new objective_id replaces it. Pure (no LCM
// instance): the node passes the received bytes in and publishes the refusals.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "arm/model/model.hpp"
#include "arm/task/objective.hpp"

namespace arm::controller {

class ObjectiveInput {
 public:
  explicit ObjectiveInput(const model::Model& model) : model_(model) {}

  struct Outcome {
    enum class Kind { kAccepted, kResend, kRefused };
    Kind kind = Kind::kRefused;
    std::int64_t sender = 0, seq = -1;  ///< of the message (0 / -1 when it did not decode)
    int reason_code = 0;                ///< refusal_t.REASON_* when refused
    std::string field, text;
  };
  Outcome receive(const void* data, int size);
  /// An objective from elsewhere (a scenario event): replaces the current one.
  void set(std::shared_ptr<const task::Objective> objective, std::int64_t sender);
  /// Drops the objective (the arm's task-encoding laws then only damp).
  void clear();

  [[nodiscard]] const std::shared_ptr<const task::Objective>& current() const { return current_; }
  [[nodiscard]] std::int64_t id() const { return current_ ? current_->id : 0; }
  [[nodiscard]] int version() const { return current_ ? current_->version : -1; }
  [[nodiscard]] std::int64_t accepted() const { return accepted_; }

 private:
  const model::Model& model_;
  std::shared_ptr<const task::Objective> current_;
  std::int64_t sender_ = 0;
  std::int64_t accepted_ = 0;
};

}  // namespace arm::controller
