// The receiving side of every arm_msgs type as the nodes run it, for the fuzz harnesses: the
// same raw-buffer count checks, decode and pure validation functions, called on untrusted bytes.
// Where a node's checks live inside its class (not in a pure function), only the part before
// them runs here; README's Fuzzing section lists which.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace arm::fuzz {

/// Runs the receive path of `type` ("arm_state_t") on `size` bytes. Returns false if the type has
/// no path here (the harness then decodes it plainly). Never throws; a crash, leak or sanitizer
/// report is the finding.
bool receive_message(std::string_view type, const std::uint8_t* data, std::size_t size);

/// The paths that check against a robot model (arm-controller's ObjectiveInput, arm-planner's
/// objective methods, the obstacle conversion): task_objective_t, planner_request_t and
/// obstacle_t. In message_paths_model.cpp, so that the other harnesses build without the model
/// and objective libraries (the quick CI run). Returns false for other types.
bool receive_model_message(std::string_view type, const std::uint8_t* data, std::size_t size);

/// Inputs above this are skipped (libFuzzer's max_len and the corpus stay far below it); it keeps
/// a harness from spending its time on sizes no arm_msgs message comes near.
inline constexpr std::size_t kMaxPacket = 4u << 20;

}  // namespace arm::fuzz
