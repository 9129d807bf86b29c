// The part of a scenario file that every node reads: the document, its top-level keys, the
// robot, the channel prefix, the clock, the duration and the timed events' common part (each
// event's `at` and kind). Each node reads its own section and its own kinds of event with its
// own reader (controller/node/controller_config.hpp for the controller), so a node's
// `--scenario` needs nothing above it; launch/scenario's load_scenario reads the whole file
// through this and those readers, so that a file every node accepts is one it accepts.
//
//   const ScenarioFile f = open_scenario_file("launch/scenarios/x.yaml");
//   if (f.has("controller")) read_controller_config(f.section("controller"), ...);
//   for (const TimedEntry& e : f.events) if (e.kind == "select") ...
//
// Errors are model::ModelError naming the file, the key path and the reason
// (arm/model/yaml_reading.hpp): "x.yaml: key 'events[2].at': 5 s is after the scenario's
// duration (4 s)". Library arm_config; no bus.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "arm/model/loaders.hpp"
#include "arm/model/yaml_reading.hpp"

namespace arm::config {

enum class Clock { kLockstep, kRealtime };

inline constexpr double kMaxDuration = 86400.0;  // [s] a day of sim time: a typo guard, not a limit

/// One entry of `events:`: at `at` seconds of state time (sim time), the one kind the entry has
/// and that kind's value, which the node that owns the kind reads: select, set_point, objective
/// (the controller), task (the planner), payload (the plant).
// Holds YamlAt (whose YAML::Node may throw on assignment): a value type used while reading files.
struct TimedEntry {       // NOLINT(bugprone-exception-escape)
  std::size_t index = 0;  ///< position in the file's list (objective ids count from it)
  double at = 0.0;        ///< [s] >= 0, at most the duration when one is given
  std::string kind;       ///< "select", "set_point", "objective", "task" or "payload"
  model::YamlAt value;    ///< the kind's value, key "events[i].<kind>"
  std::string key;        ///< "events[i]", for messages
};

struct ScenarioFile {  // NOLINT(bugprone-exception-escape)
  std::string file;    ///< as given
  model::YamlAt doc;   ///< the whole document (a mapping of the known top-level keys)
  std::string robot;   ///< as written (a shipped name, a robot .yaml path or a bare .urdf path)
  model::RobotDescription robot_description;
  std::string prefix;              ///< `prefix`; "" = the robot's name
  std::optional<Clock> clock;      ///< `clock`; absent: the program's default
  double duration = 0.0;           ///< [s] `duration` of sim time; 0 = not given (until stopped)
  std::vector<TimedEntry> events;  ///< `events`, in file order

  [[nodiscard]] bool has(const std::string& section) const { return doc.has(section); }
  /// The top-level key `name` (throws naming it when absent).
  [[nodiscard]] model::YamlAt section(const std::string& name) const { return doc.child(name); }
  [[nodiscard]] const std::string& channel_prefix() const {
    return prefix.empty() ? robot_description.model.name : prefix;
  }
  /// "<file>: events[i]", where an event's messages say it came from.
  [[nodiscard]] std::string origin(const TimedEntry& e) const { return file + ": " + e.key; }
};

/// Reads the common part of a scenario file and checks it: a mapping of known top-level keys,
/// the robot loaded (`robots_dir` searched first for a shipped name, see
/// model::robot_search_path; a .yaml or bare .urdf path relative to the scenario's folder),
/// clock lockstep or realtime, duration in (0, kMaxDuration], every event with `at` and exactly
/// one kind. `robot_override` (a command line's --robot) replaces the file's robot: key, which
/// may then be absent. The sections and the kinds' values are not read here.
ScenarioFile open_scenario_file(const std::string& file, const std::string& robots_dir = "",
                                const std::string& robot_override = "");

}  // namespace arm::config
