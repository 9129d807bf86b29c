#include "arm_geometry.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>

#include "arm/model/kinematics.hpp"
#include "message_json.hpp"

namespace arm::viewer {

using nlohmann::json;

namespace {

json pose_json(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond r(T.rotation());
  const Eigen::Vector3d p = T.translation();
  return json::array({p.x(), p.y(), p.z(), r.w(), r.x(), r.y(), r.z()});
}

// A mesh as flat arrays for three.js: vertices x y z ..., triangles i j k ...; at most
// max_triangles triangles (decimated_mesh).
void add_mesh_arrays(const model::Shape& s, std::size_t max_triangles, json& out) {
  const model::TriangleMesh mesh = decimated_mesh(s, max_triangles);
  std::vector<double> vertices;
  vertices.reserve(3 * mesh.vertices.size());
  for (const auto& v : mesh.vertices) vertices.insert(vertices.end(), {v.x(), v.y(), v.z()});
  std::vector<int> triangles;
  triangles.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles) triangles.insert(triangles.end(), {t[0], t[1], t[2]});
  out["vertices"] = std::move(vertices);
  out["triangles"] = std::move(triangles);
  out["source_triangles"] = s.triangles.size();
}

json shape_json(const model::Shape& s) {
  const char* kind = s.kind == model::Shape::Kind::kBox        ? "box"
                     : s.kind == model::Shape::Kind::kCylinder ? "cylinder"
                     : s.kind == model::Shape::Kind::kMesh     ? "mesh"
                                                               : "sphere";
  json out = {{"kind", kind},
              {"size", {s.size.x(), s.size.y(), s.size.z()}},
              {"pose", pose_json(s.origin)}};
  if (s.kind == model::Shape::Kind::kMesh) add_mesh_arrays(s, kMaxMeshTriangles, out);
  return out;
}

// The visual meshes of a body (visual primitives are not sent: the collision shapes are drawn).
json visual_meshes_json(const std::vector<model::Shape>& visual) {
  json out = json::array();
  for (const auto& s : visual) {
    if (s.kind != model::Shape::Kind::kMesh) continue;
    json m = {{"kind", "mesh"}, {"pose", pose_json(s.origin)}};
    add_mesh_arrays(s, kMaxMeshTriangles, m);
    out.push_back(std::move(m));
  }
  return out;
}

bool finite_of_size(const std::vector<double>& q, int n) {
  return static_cast<int>(q.size()) == n &&
         std::all_of(q.begin(), q.end(), [](double x) { return std::isfinite(x); });
}

}  // namespace

model::TriangleMesh decimated_mesh(const model::Shape& s, std::size_t max_triangles) {
  model::TriangleMesh mesh{s.vertices, s.triangles};
  if (mesh.triangles.size() <= max_triangles || mesh.vertices.empty()) return mesh;
  Eigen::Vector3d lo = mesh.vertices.front(), hi = lo;
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double diagonal = std::max((hi - lo).norm(), 1e-12);
  // Vertex clustering (Rossignac and Borrel (1993), "Multi-resolution 3D approximations for
  // rendering complex scenes"): vertices on a grid of cell size h merge into the first of their
  // cell, triangles that lose a corner go; h doubles until few enough remain.
  for (double cell = diagonal / 4096; mesh.triangles.size() > max_triangles; cell *= 2) {
    std::map<std::array<std::int64_t, 3>, int> index;
    std::vector<int> remap(s.vertices.size());
    model::TriangleMesh coarse;
    for (std::size_t i = 0; i < s.vertices.size(); ++i) {
      const Eigen::Vector3d g = ((s.vertices[i] - lo) / cell).array().floor().matrix();
      const std::array<std::int64_t, 3> key{static_cast<std::int64_t>(g.x()),
                                            static_cast<std::int64_t>(g.y()),
                                            static_cast<std::int64_t>(g.z())};
      const auto [it, added] = index.emplace(key, static_cast<int>(coarse.vertices.size()));
      if (added) coarse.vertices.push_back(s.vertices[i]);
      remap[i] = it->second;
    }
    for (const auto& t : s.triangles) {
      const Eigen::Vector3i r(remap[static_cast<std::size_t>(t[0])],
                              remap[static_cast<std::size_t>(t[1])],
                              remap[static_cast<std::size_t>(t[2])]);
      if (r[0] != r[1] && r[1] != r[2] && r[0] != r[2]) coarse.triangles.push_back(r);
    }
    mesh = std::move(coarse);
  }
  return mesh;
}

ArmGeometry::ArmGeometry(model::Model model) : model_(std::move(model)), data_(model_) {}

json ArmGeometry::description() const {
  json bodies = json::array();
  for (const auto& b : model_.bodies) {
    json shapes = json::array();
    for (const auto& s : b.collision) shapes.push_back(shape_json(s));
    bodies.push_back({{"name", b.name},
                      {"parent", b.parent},
                      {"joint", b.joint.name},
                      {"lower", b.joint.lower},
                      {"upper", b.joint.upper},
                      {"shapes", std::move(shapes)},
                      {"visual_meshes", visual_meshes_json(b.visual)}});
  }
  json base = json::array();
  for (const auto& s : model_.base_collision) base.push_back(shape_json(s));
  const model::Frame& ee = model_.end_effector_frame();
  return {
      {"name", model_.name},
      {"dof", model_.dof()},
      {"bodies", std::move(bodies)},
      {"base_shapes", std::move(base)},
      {"base_visual_meshes", visual_meshes_json(model_.base_visual)},
      {"end_effector", {{"name", ee.name}, {"body", ee.body}, {"offset", pose_json(ee.offset)}}}};
}

json ArmGeometry::frames(const std::vector<double>& q) {
  if (!finite_of_size(q, dof())) return nullptr;
  const Eigen::VectorXd qv = Eigen::Map<const Eigen::VectorXd>(q.data(), dof());
  const auto& T = model::forward_kinematics(model_, data_, qv);
  json out = json::array();
  for (const auto& t : T) out.push_back(pose_json(t));
  out.push_back(pose_json(model::end_effector_pose(model_, data_, qv)));
  return out;
}

Eigen::Vector3d ArmGeometry::end_effector_position(const std::vector<double>& q) {
  const Eigen::VectorXd qv = Eigen::Map<const Eigen::VectorXd>(q.data(), dof());
  return model::end_effector_pose(model_, data_, qv).translation();
}

std::vector<controller::TrajectoryKnot> trajectory_knots(
    const arm_msgs::reference_trajectory_t& m) {
  std::vector<controller::TrajectoryKnot> knots;
  const auto n = static_cast<std::size_t>(std::max(m.num_joints, 0));
  for (const auto& k : m.knots) {
    if (k.q.size() != n || k.qd.size() != n || k.qdd.size() != n) return {};
    if (!knots.empty() && !(k.t > knots.back().t)) return {};
    controller::TrajectoryKnot c;
    c.t = k.t;
    c.q = Eigen::Map<const Eigen::VectorXd>(k.q.data(), static_cast<Eigen::Index>(n));
    c.qd = Eigen::Map<const Eigen::VectorXd>(k.qd.data(), static_cast<Eigen::Index>(n));
    c.qdd = Eigen::Map<const Eigen::VectorXd>(k.qdd.data(), static_cast<Eigen::Index>(n));
    knots.push_back(std::move(c));
  }
  return knots;
}

json ArmGeometry::trajectory_json(const arm_msgs::reference_trajectory_t& m) {
  json out = {{"type", "trajectory"},
              {"id", m.trajectory_id},
              {"version", m.version},
              {"sender_id", id_json(m.sender_id)}};
  const auto knots = trajectory_knots(m);
  json knots_q = json::array();
  for (const auto& k : m.knots) knots_q.push_back(k.q);
  out["knots_q"] = std::move(knots_q);
  json path = json::array();
  if (!knots.empty() && m.num_joints == dof() && m.interpolation >= 1 && m.interpolation <= 4) {
    const auto interp = static_cast<controller::Interpolation>(m.interpolation);
    const double t0 = knots.front().t, t1 = knots.back().t;
    const int samples = knots.size() == 1 ? 1 : 64;
    for (int i = 0; i < samples; ++i) {
      const double t = samples == 1 ? t0 : t0 + (t1 - t0) * i / (samples - 1);
      const auto r = controller::sample_trajectory(knots, interp, t);
      if (!r.q.allFinite()) continue;
      const Eigen::Vector3d p = model::end_effector_pose(model_, data_, r.q).translation();
      path.push_back({p.x(), p.y(), p.z()});
    }
    out["duration"] = t1 - t0;
  }
  out["ee_path"] = std::move(path);
  return out;
}

}  // namespace arm::viewer
