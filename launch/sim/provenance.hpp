// What ran, for the first event of a run's log (messages/provenance_t.lcm): the scenario file,
// the robot file and the model file it names (paths, SHA-256, the scenario's and robot file's
// text), and the build (project version, source revision, build type). The process that writes
// the log (arm-logger given --scenario, arm-sim given --log) writes it straight into the file
// before it records anything from the bus.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "arm/launch/scenario.hpp"
#include "arm_msgs/provenance_t.hpp"
#include "bus_log.hpp"

namespace arm::launch {

/// The build this program comes from, fixed when it was configured.
struct BuildInfo {
  std::string project_version;  ///< CMake project version, "0.1.0"
  std::string source_revision;  ///< git commit (+ "-dirty"), or "unknown"
  std::string build_type;       ///< CMAKE_BUILD_TYPE, "" when none was set
};
BuildInfo build_info();

/// SHA-256 of `bytes`, 64 lowercase hex digits.
std::string sha256_hex(std::string_view bytes);

/// The message for scenario `s` (loaded by load_scenario, so its robot is resolved as the
/// nodes resolve it). `writer` names the program, `run_mode` how the run was started ("" if not
/// known). Reads the files again; throws std::runtime_error naming a file it cannot read.
arm_msgs::provenance_t make_provenance(const Scenario& s, const std::string& writer,
                                       const std::string& run_mode, std::int64_t sender_id);

/// "<prefix>/PROVENANCE": the scenario's channel prefix (the robot's name by default).
std::string provenance_channel(const Scenario& s);

/// Writes make_provenance(...) as the next event of `log` (call it before the bus is first
/// dispatched, so that it is the log's first event). Throws std::runtime_error when a file
/// cannot be read or the event cannot be written.
void write_provenance(logger::BusLog& log, const Scenario& s, const std::string& writer,
                      const std::string& run_mode);

}  // namespace arm::launch
