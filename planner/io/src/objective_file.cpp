#include "arm/planner/objective_file.hpp"

#include <fmt/format.h>

#include <map>

namespace arm::planner {
namespace {

using model::ModelError;
using model::YamlAt;

[[noreturn]] void fail(const YamlAt& at, const std::string& reason) {
  throw ModelError(
      fmt::format("{}: key '{}': {}", at.file, at.key.empty() ? "(top)" : at.key, reason));
}

std::vector<double> numbers(const YamlAt& at, std::size_t expected = 0) {
  const std::size_t n = at.sequence_size();
  if (expected != 0 && n != expected)
    fail(at, fmt::format("must be a list of {} numbers, got {}", expected, n));
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(at.at(i).number());
  return out;
}

Eigen::Quaterniond quaternion(const YamlAt& at) {
  const std::vector<double> v = numbers(at, 4);
  return {v[0], v[1], v[2], v[3]};
}

double points_code(const YamlAt& t) {
  if (!t.has("points")) return 1.0;
  const YamlAt p = t.child("points");
  const std::string v = p.text();
  if (v == "tool") return 0.0;
  if (v == "arm") return 1.0;
  fail(p,
       fmt::format("'{}' is not 'tool' (the tool point only) or 'arm' (every control point)", v));
}

task::Obstacle read_obstacle(const YamlAt& o, int index) {
  o.only_keys({"id", "name", "sphere", "box", "cylinder", "position", "quaternion"});
  task::Obstacle ob;
  ob.id = o.has("id") ? static_cast<int>(o.number("id")) : index + 1;
  if (o.has("name")) ob.name = o.child("name").text();
  const int shapes = int{o.has("sphere")} + int{o.has("box")} + int{o.has("cylinder")};
  if (shapes != 1) fail(o, "an obstacle has exactly one of 'sphere', 'box' and 'cylinder'");
  if (o.has("sphere")) {
    const YamlAt s = o.child("sphere");
    s.only_keys({"radius"});
    ob.shape = task::Obstacle::Shape::kSphere;
    ob.dims = {s.number("radius"), 0.0, 0.0};
  } else if (o.has("box")) {
    const YamlAt s = o.child("box");
    s.only_keys({"size"});
    ob.shape = task::Obstacle::Shape::kBox;
    ob.dims = s.child("size").vector3();
  } else {
    const YamlAt s = o.child("cylinder");
    s.only_keys({"radius", "length"});
    ob.shape = task::Obstacle::Shape::kCylinder;
    ob.dims = {s.number("radius"), s.number("length"), 0.0};
  }
  ob.pose = Eigen::Isometry3d::Identity();
  ob.pose.translation() = o.child("position").vector3();
  if (o.has("quaternion")) {
    const Eigen::Quaterniond q = quaternion(o.child("quaternion"));
    if (std::abs(q.norm() - 1.0) > 1e-6)
      fail(o.child("quaternion"), fmt::format("must have unit norm, has {}", q.norm()));
    ob.pose.linear() = q.toRotationMatrix();
  }
  return ob;
}

task::Term read_term(const YamlAt& t) {
  task::Term term;
  const std::string kind = t.child("kind").text();
  term.weight = t.number_or("weight", 1.0);
  if (t.has("label")) term.label = t.child("label").text();
  auto& p = term.params;
  if (kind == "endpoint") {
    t.only_keys({"kind", "weight", "label", "space"});
    term.kind = task::TermKind::kEndpointQuadratic;
    const std::string space = t.has("space") ? t.child("space").text() : "task";
    if (space != "task" && space != "joint")
      fail(t.child("space"), fmt::format("'{}' is not 'task' or 'joint'", space));
    term.space = space == "task" ? task::Space::kTask : task::Space::kJoint;
  } else if (kind == "newton") {
    t.only_keys({"kind", "weight", "label", "obstacle", "softening", "points"});
    term.kind = task::TermKind::kObstacleNewton;
    p = {t.number_or("obstacle", -1.0), t.number_or("softening", 0.0), points_code(t)};
  } else if (kind == "firas") {
    t.only_keys({"kind", "weight", "label", "obstacle", "influence", "rho_min", "points"});
    term.kind = task::TermKind::kObstacleFiras;
    p = {t.number_or("obstacle", -1.0), t.number("influence"), t.number_or("rho_min", 1e-3),
         points_code(t)};
  } else if (kind == "curve") {
    t.only_keys({"kind", "weight", "label", "alpha2", "alpha3", "frame", "a2", "a3"});
    term.kind = task::TermKind::kCurveTrace;
    const std::vector<double> a2 = t.has("a2") ? numbers(t.child("a2")) : std::vector<double>{};
    const std::vector<double> a3 = t.has("a3") ? numbers(t.child("a3")) : std::vector<double>{};
    const std::size_t m = std::max(a2.size(), a3.size());
    const Eigen::Quaterniond f =
        t.has("frame") ? quaternion(t.child("frame")) : Eigen::Quaterniond::Identity();
    p = {t.number_or("alpha2", 1.0), t.number_or("alpha3", 1.0), f.w(), f.x(), f.y(), f.z(),
         static_cast<double>(m)};
    for (std::size_t k = 0; k < m; ++k) p.push_back(k < a2.size() ? a2[k] : 0.0);
    for (std::size_t k = 0; k < m; ++k) p.push_back(k < a3.size() ? a3[k] : 0.0);
  } else if (kind == "impedance") {
    t.only_keys({"kind", "weight", "label", "stiffness", "damping"});
    term.kind = task::TermKind::kImpedance;
    const Eigen::Vector3d k = t.child("stiffness").vector3();
    p = {k.x(), k.y(), k.z()};
    if (t.has("damping")) {
      const Eigen::Vector3d d = t.child("damping").vector3();
      p.insert(p.end(), {d.x(), d.y(), d.z()});
    }
  } else if (kind == "navigation") {
    t.only_keys({"kind", "weight", "label", "kappa", "workspace_radius", "workspace_center"});
    term.kind = task::TermKind::kNavigation;
    const Eigen::Vector3d c =
        t.has("workspace_center") ? t.child("workspace_center").vector3() : Eigen::Vector3d::Zero();
    p = {t.number("kappa"), t.number("workspace_radius"), c.x(), c.y(), c.z()};
  } else if (kind == "joint_limit") {
    t.only_keys({"kind", "weight", "label", "influence", "s_min"});
    term.kind = task::TermKind::kJointLimit;
    term.space = task::Space::kJoint;
    p = {t.number("influence"), t.number_or("s_min", 1e-3)};
  } else {
    fail(t.child("kind"),
         fmt::format("unknown term kind '{}'; kinds: endpoint, newton, firas, curve, impedance, "
                     "navigation, joint_limit",
                     kind));
  }
  return term;
}

}  // namespace

ToolSpec read_tool(const YamlAt& at) {
  ToolSpec spec;
  if (!at.has("tool")) return spec;
  const YamlAt tool = at.child("tool");
  tool.only_keys({"link", "point"});
  if (tool.has("link")) spec.link = tool.child("link").text();
  if (tool.has("point")) spec.point = tool.child("point").vector3();
  return spec;
}

task::Objective read_objective(const YamlAt& at, const model::Model& model, std::int64_t id) {
  at.only_keys({"goal", "tool", "obstacles", "terms"});
  task::Objective o;
  o.id = id;
  o.version = 0;
  if (at.has("goal")) {
    const YamlAt g = at.child("goal");
    g.only_keys({"position", "q", "orientation"});
    const bool position = g.has("position"), joints = g.has("q");
    if (g.has("position")) o.goal_position = g.child("position").vector3();
    if (joints) {
      const std::vector<double> q = numbers(g.child("q"), static_cast<std::size_t>(model.dof()));
      o.q_goal = Eigen::Map<const Eigen::VectorXd>(q.data(), model.dof());
    }
    if (g.has("orientation")) {
      if (!position) fail(g, "an orientation goal needs a position");
      o.goal_orientation = quaternion(g.child("orientation"));
    }
    o.goal_kind = g.has("orientation") ? task::GoalKind::kTaskPose
                  : position && joints ? task::GoalKind::kJointAndTaskPosition
                  : position           ? task::GoalKind::kTaskPosition
                  : joints             ? task::GoalKind::kJoint
                                       : task::GoalKind::kNone;
  }
  const ToolSpec tool = read_tool(at);
  try {
    o.tool = task::tool_point(model, tool.link, tool.point);
  } catch (const task::ObjectiveError& e) {
    fail(at.child("tool"), e.what());
  }
  if (at.has("obstacles")) {
    const YamlAt obs = at.child("obstacles");
    for (std::size_t i = 0; i < obs.sequence_size(); ++i)
      o.obstacles.push_back(read_obstacle(obs.at(i), static_cast<int>(i)));
  }
  const YamlAt terms = at.child("terms");
  for (std::size_t i = 0; i < terms.sequence_size(); ++i) o.terms.push_back(read_term(terms.at(i)));
  try {
    validate(o, model);
  } catch (const task::ObjectiveError& e) {
    fail(at, e.what());
  }
  return o;
}

task::Objective load_objective_file(const std::string& file, const model::Model& model,
                                    std::int64_t id) {
  return read_objective(model::load_yaml_file(file), model, id);
}

}  // namespace arm::planner
