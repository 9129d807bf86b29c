#include "plant_scenario.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>

#include "arm/planner/objective_file.hpp"
#include "arm/plant/plant.hpp"

namespace arm::plant {

using model::YamlAt;

PlantOptions read_plant_section(const config::ScenarioFile& f) {
  PlantOptions o;
  if (f.has("plant")) o = load_plant_options(f.file, "plant");  // its errors name file and key
  if (f.robot_description.actuators_assumed &&
      !(f.has("plant") && f.section("plant").has("motors"))) {
    o.motors = false;
  }
  return o;
}

std::vector<double> read_initial_q(const YamlAt& at, const model::Model& robot) {
  std::vector<double> q = at.joint_vector(robot.dof(), robot.name);
  for (std::size_t i = 0; i < q.size(); ++i) {
    const model::Joint& j = robot.bodies[i].joint;
    if (q[i] < j.lower || q[i] > j.upper) {
      at.at(i).fail(fmt::format("{} {} is outside joint '{}''s range [{}, {}]", q[i],
                                j.type == model::JointType::kPrismatic ? "m" : "rad", j.name,
                                j.lower, j.upper));
    }
  }
  return q;
}

PayloadEvent read_payload_event(const config::ScenarioFile& f, const config::TimedEntry& e) {
  const YamlAt& at = e.value;
  at.only_keys({"mass", "com"});
  const model::Model& m = f.robot_description.model;
  PayloadEvent p;
  p.at = e.at;
  p.origin = f.origin(e);
  const YamlAt mass = at.child("mass");
  p.mass = mass.non_negative();
  double total = 0.0;
  for (const model::Body& b : m.bodies) total += b.inertial.mass;
  if (!std::isfinite(p.mass) || p.mass > 10.0 * total) {
    mass.fail(fmt::format("{} kg is more than 10 times robot '{}''s total mass ({} kg)", p.mass,
                          m.name, 10.0 * total));
  }
  if (at.has("com")) {
    const YamlAt com = at.child("com");
    if (!com.node.IsSequence() || com.node.size() != 3) {
      com.fail("must be a list of 3 numbers [m] (x, y, z in the last body's frame)");
    }
    p.com = Eigen::Vector3d(com.at(0).number(), com.at(1).number(), com.at(2).number());
    const double r = p.com.norm();
    if (!std::isfinite(r) || r > kMaxPayloadOffset) {
      com.fail(
          fmt::format("is {} m from the last body's origin; at most {} m", r, kMaxPayloadOffset));
    }
  }
  return p;
}

ObstacleSchedule obstacle_schedule(std::vector<TimedObjective> events) {
  std::stable_sort(events.begin(), events.end(),
                   [](const TimedObjective& a, const TimedObjective& b) { return a.at < b.at; });
  ObstacleSchedule out;
  for (const TimedObjective& e : events) {
    if (e.at <= 0.0) {
      out.initial = contact_obstacles(*e.objective);
      continue;
    }
    ObstacleEvent ev;
    ev.at = e.at;
    ev.objective_id = e.objective->id;
    ev.objective_version = e.objective->version;
    ev.obstacles = contact_obstacles(*e.objective);
    ev.origin = e.origin;
    out.later.push_back(std::move(ev));
  }
  return out;
}

ObstacleSchedule read_obstacle_schedule(const config::ScenarioFile& f) {
  std::vector<task::Objective> objectives;
  std::vector<const config::TimedEntry*> entries;
  for (const config::TimedEntry& e : f.events) {
    if (e.kind != "objective" && e.kind != "task") continue;
    objectives.push_back(planner::read_objective(e.value, f.robot_description.model,
                                                 static_cast<std::int64_t>(e.index) + 1));
    entries.push_back(&e);
  }
  std::vector<TimedObjective> timed;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    timed.push_back({entries[i]->at, &objectives[i], f.origin(*entries[i])});
  }
  return obstacle_schedule(std::move(timed));
}

PlantNodeOptions plant_node_options_from(const config::ScenarioFile& f, const PlantOptions& plant,
                                         PlantNodeOptions base) {
  PlantNodeOptions opt = std::move(base);
  opt.prefix = f.prefix;
  if (f.clock) {
    opt.clock = *f.clock == config::Clock::kLockstep ? ClockMode::kLockstep : ClockMode::kRealtime;
  }
  if (f.duration > 0.0) opt.duration = f.duration;
  opt.initial_q = f.has("initial_q")
                      ? read_initial_q(f.section("initial_q"), f.robot_description.model)
                      : std::vector<double>{};
  opt.initial_q_origin = fmt::format("{}: initial_q", f.file);
  opt.max_command_age = plant.max_command_age;  // the plant section's (its command gate)
  opt.payloads.clear();
  for (const config::TimedEntry& e : f.events) {
    if (e.kind == "payload") opt.payloads.push_back(read_payload_event(f, e));
  }
  std::stable_sort(opt.payloads.begin(), opt.payloads.end(),
                   [](const PayloadEvent& a, const PayloadEvent& b) { return a.at < b.at; });
  opt.obstacle_events = read_obstacle_schedule(f).later;
  return opt;
}

}  // namespace arm::plant
