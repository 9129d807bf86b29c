// The bus side of task objectives: task_objective_t and obstacle_t to and from the objective
// library's types, and the array-count check a receiver runs before decoding. Every node that
// sends or receives objectives (arm-controller, arm-planner, armctl) uses these, so the mapping
// lives in one place.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "arm/model/model.hpp"
#include "arm/task/objective.hpp"
#include "arm_msgs/obstacle_t.hpp"
#include "arm_msgs/task_objective_t.hpp"

namespace arm::planner::wire {

/// Why `size` bytes cannot be a task_objective_t (fingerprint, or an array count that cannot fit
/// in the bytes that follow it), or nullopt if the counts fit (decode() then has the last word).
std::optional<std::string> objective_counts_problem(const void* data, int size);

/// The same for a planner_request_t.
std::optional<std::string> request_counts_problem(const void* data, int size);

/// A field of a received message that is wrong, and why (for a refusal_t).
struct FieldError {
  int reason_code = 0;  ///< refusal_t.REASON_*
  std::string field;    ///< e.g. "terms[1].params"
  std::string text;
};

/// The objective a task_objective_t describes, validated against the model (task::validate),
/// or the first field that is wrong.
struct Converted {
  std::optional<task::Objective> objective;
  FieldError error;
};
Converted objective_from_message(const arm_msgs::task_objective_t& message,
                                 const model::Model& model);

/// An obstacle_t as the library's Obstacle (no validation beyond the shape code; validate()
/// checks dims and quaternions); nullopt for an unknown shape code.
std::optional<task::Obstacle> obstacle_from_message(const arm_msgs::obstacle_t& message);
arm_msgs::obstacle_t obstacle_to_message(const task::Obstacle& obstacle);
/// The first `count` obstacles of a message appended to `out`; the first one with a non-finite
/// value or an unknown shape code is the error ("obstacles[i]").
std::optional<FieldError> obstacles_from_messages(const std::vector<arm_msgs::obstacle_t>& in,
                                                  int count, std::vector<task::Obstacle>& out);

/// Fills every field of `out` except the header (utime, sender_id, seq) from the objective.
/// `tool_link` and `tool_offset` are what the objective's tool point was built from with
/// tool_point() ("" = the end effector; offset in that frame).
void objective_to_message(const task::Objective& objective, const std::string& tool_link,
                          const Eigen::Vector3d& tool_offset, arm_msgs::task_objective_t& out);

}  // namespace arm::planner::wire
