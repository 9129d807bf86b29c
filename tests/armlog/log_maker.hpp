// Makes LCM logs for the armlog tests in-process: PlantNode and ControllerNode in lockstep on one
// memq:// lcm::LCM, every message recorded with lcm::LogFile::writeEvent from a subscriber on
// ".*" (what lcm-logger does on a real bus), plus what the senders counted.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "controller_node.hpp"
#include "plant_node.hpp"

namespace arm::armlog::test {

inline constexpr std::int64_t kPlantSession = 4242;
inline constexpr std::int64_t kControllerSession = 5151;
inline constexpr std::int64_t kTool = 99;  // the test's own sender (reference, selects, ...)
inline constexpr const char* kPrefix = "arm1";
inline constexpr std::int64_t kSwapAt = 1500;       // state seq: select computed_torque
inline constexpr std::int64_t kResetAt = 1200;      // state seq: ACTION_RESET
inline constexpr std::int64_t kBadCommandAt = 700;  // state seq: a command with 3 values
inline constexpr std::int64_t kDropEvery = 100;     // the second log misses every 100th new state

struct RecordedRun {
  std::string log;          ///< every message
  std::string dropped_log;  ///< the same without every kDropEvery-th new state
  std::int64_t dropped = 0;
  std::vector<std::uint64_t> event_offsets;  ///< start of each event in `log`; then its size
  std::vector<std::string> event_channels;
  plant::PlantNodeSummary plant;
  controller::ControllerNodeCounters controller;
  std::int64_t controller_refusals = 0;  ///< REFUSAL messages the controller sent
  std::int64_t plant_refusals = 0;       ///< ... and the plant
  std::int64_t tool_messages_select = 0, tool_messages_reference = 0, tool_messages_sim = 0,
               tool_messages_command = 0;
  std::int64_t swaps = 0;
  std::string scenario;  ///< a scenario YAML with the plant: section the run used
};

/// Runs `duration` s of sim time of planar_2link (motors, rigid gears, friction, saturation,
/// stops) under pd_gravity toward a set point, with a malformed select at state 100, a command
/// of the wrong size at kBadCommandAt, a reset at kResetAt, pause/step/resume sim controls and a
/// swap to computed_torque at kSwapAt. Files go to `dir`.
RecordedRun record_run(const std::string& dir, double duration);

/// Runs whose Lyapunov monitor fires, after tests/controller_node/controller_node_memq_test.cpp,
/// on the rigid plant (motors, friction, saturation and stops off):
///  - kWrongModel: planar_2link under computed_torque toward a set point with the controller's
///    robot file at half the plant's inertial parameters; the law believes its model and claims
///    V' = -e'^T Kd e', and LYAPUNOV reports CERT_VIOLATED by the V' test within the first second;
///  - kUnderstatedSpeed: pendulum_1dof under pd_tracking following a 0.5 rad, 0.2 rad/s sine
///    whose ARM_REFERENCE declares a speed bound 30 times too small; the error leaves the Theorem
///    4 envelope and LYAPUNOV reports CERT_VIOLATED by the envelope test.
enum class Violating { kWrongModel, kUnderstatedSpeed };
struct ViolationRun {
  std::string log;
  std::int64_t violations = 0;  ///< the controller's own count of CERT_VIOLATED reports
  std::int64_t reports = 0;     ///< LYAPUNOV reports it sent
};
ViolationRun record_violation_run(const std::string& dir, Violating what, double duration);

/// The gains of the run's pd_gravity and of its computed_torque.
controller::ParameterValues pd_gravity_gains();
controller::ParameterValues computed_torque_gains();

}  // namespace arm::armlog::test
