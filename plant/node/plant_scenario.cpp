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

void add_contact_obstacles(const task::Objective& objective, std::vector<ContactObstacle>& world) {
  for (const task::Obstacle& o : objective.obstacles) {
    ContactObstacle c;
    c.id = o.id;
    c.name = o.name;
    c.shape.kind = o.shape == task::Obstacle::Shape::kBox        ? model::Shape::Kind::kBox
                   : o.shape == task::Obstacle::Shape::kCylinder ? model::Shape::Kind::kCylinder
                                                                 : model::Shape::Kind::kSphere;
    c.shape.size = o.dims;
    c.shape.origin = o.pose;
    const bool seen = std::any_of(world.begin(), world.end(), [&](const ContactObstacle& x) {
      return x.id == c.id && x.shape.kind == c.shape.kind && x.shape.size == c.shape.size &&
             x.shape.origin.matrix() == c.shape.origin.matrix();
    });
    if (!seen) world.push_back(std::move(c));
  }
}

std::vector<ContactObstacle> read_contact_obstacles(const config::ScenarioFile& f) {
  std::vector<ContactObstacle> world;
  for (const config::TimedEntry& e : f.events) {
    if (e.kind != "objective" && e.kind != "task") continue;
    // (the id does not matter here: only the obstacles are kept)
    add_contact_obstacles(planner::read_objective(e.value, f.robot_description.model, 1), world);
  }
  return world;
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
  return opt;
}

}  // namespace arm::plant
