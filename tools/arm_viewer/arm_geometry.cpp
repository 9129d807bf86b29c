#include "arm_geometry.hpp"

#include <algorithm>
#include <cmath>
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

json shape_json(const model::Shape& s) {
  const char* kind = s.kind == model::Shape::Kind::kBox        ? "box"
                     : s.kind == model::Shape::Kind::kCylinder ? "cylinder"
                                                               : "sphere";
  return {{"kind", kind},
          {"size", {s.size.x(), s.size.y(), s.size.z()}},
          {"pose", pose_json(s.origin)}};
}

bool finite_of_size(const std::vector<double>& q, int n) {
  return static_cast<int>(q.size()) == n &&
         std::all_of(q.begin(), q.end(), [](double x) { return std::isfinite(x); });
}

}  // namespace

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
                      {"shapes", std::move(shapes)}});
  }
  json base = json::array();
  for (const auto& s : model_.base_collision) base.push_back(shape_json(s));
  const model::Frame& ee = model_.end_effector_frame();
  return {
      {"name", model_.name},
      {"dof", model_.dof()},
      {"bodies", std::move(bodies)},
      {"base_shapes", std::move(base)},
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
