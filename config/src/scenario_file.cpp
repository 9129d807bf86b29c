#include "arm/config/scenario_file.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <utility>

namespace arm::config {

using model::YamlAt;

ScenarioFile open_scenario_file(const std::string& file, const std::string& robots_dir,
                                const std::string& robot_override) {
  ScenarioFile f;
  f.file = file;
  f.doc = model::load_yaml_file(file);
  const YamlAt& doc = f.doc;
  if (!doc.node.IsMap()) {
    throw model::ModelError(
        fmt::format("{}: the file must be a YAML mapping (robot:, clock:, ...)", file));
  }
  for (const char* k : {"obstacles", "goal"}) {
    if (doc.has(k)) {
      doc.child(k).fail(
          "goals and obstacles belong to an objective: put them in an event's 'objective:' (the "
          "controller's) or 'task:' (the planner's)");
    }
  }
  doc.only_keys({"name", "description", "cites", "robot", "prefix", "clock", "duration",
                 "initial_q", "plant", "controller", "planner", "events", "expect"});

  if (robot_override.empty()) {
    const YamlAt robot = doc.child("robot");
    f.robot = robot.text();
    std::string robot_ref = f.robot;
    const std::filesystem::path as_path(f.robot);
    if ((as_path.extension() == ".yaml" || as_path.extension() == ".yml" ||
         as_path.extension() == ".urdf") &&
        as_path.is_relative()) {
      robot_ref = (std::filesystem::path(file).parent_path() / as_path).string();
    }
    try {
      f.robot_description = model::load_robot(robot_ref, model::robot_search_path(robots_dir));
    } catch (const model::ModelError& e) {
      robot.fail(e.what());
    }
  } else {
    if (doc.has("robot")) (void)doc.child("robot").text();  // still a string
    f.robot = robot_override;
    f.robot_description = model::load_robot(robot_override, model::robot_search_path(robots_dir));
  }

  if (doc.has("prefix")) f.prefix = doc.child("prefix").text();
  if (doc.has("clock")) {
    const YamlAt c = doc.child("clock");
    const std::string clock = c.text();
    if (clock == "lockstep") {
      f.clock = Clock::kLockstep;
    } else if (clock == "realtime") {
      f.clock = Clock::kRealtime;
    } else {
      c.fail(fmt::format("must be lockstep or realtime, got '{}'", clock));
    }
  }
  if (doc.has("duration")) {
    const YamlAt duration = doc.child("duration");
    f.duration = duration.positive();
    if (f.duration > kMaxDuration) {
      duration.fail(fmt::format("must be at most {} s, got {}", kMaxDuration, f.duration));
    }
  }

  if (doc.has("events")) {
    const YamlAt events = doc.child("events");
    const std::size_t n = events.sequence_size();
    f.events.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const YamlAt e = events.at(i);
      e.only_keys({"at", "select", "set_point", "objective", "task", "payload"});
      TimedEntry t;
      t.index = i;
      t.key = e.key;
      const YamlAt at = e.child("at");
      t.at = at.non_negative();
      if (f.duration > 0.0 && t.at > f.duration) {
        at.fail(fmt::format("{} s is after the scenario's duration ({} s)", t.at, f.duration));
      }
      int kinds = 0;
      for (const char* kind : {"payload", "select", "objective", "task", "set_point"}) {
        if (!e.has(kind)) continue;
        ++kinds;
        t.kind = kind;
        t.value = e.child(kind);
      }
      if (kinds != 1) {
        e.fail(
            "an event has exactly one of 'select', 'set_point', 'objective', 'task' and "
            "'payload'");
      }
      f.events.push_back(std::move(t));
    }
  }
  return f;
}

}  // namespace arm::config
