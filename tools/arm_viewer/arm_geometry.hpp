// The arm as the page draws it: the kinematic description once (bodies, parents, joints,
// collision shapes, visual meshes), then the body frames at each state through the model library's
// forward kinematics, so the drawing has the plant's geometry and the page computes none.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "arm/controller/reference_trajectory.hpp"
#include "arm/model/data.hpp"
#include "arm/model/mesh.hpp"
#include "arm/model/model.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"

namespace arm::viewer {

/// The most triangles the page gets of one mesh; a larger one is decimated (decimated_mesh).
inline constexpr std::size_t kMaxMeshTriangles = 20000;

/// A mesh shape's triangles, at most `max_triangles` of them: the mesh itself when it has few
/// enough, else merged by vertex clustering on the coarsest grid needed (a drawing aid only).
model::TriangleMesh decimated_mesh(const model::Shape& s, std::size_t max_triangles);

class ArmGeometry {
 public:
  explicit ArmGeometry(model::Model model);

  [[nodiscard]] const model::Model& model() const { return model_; }
  [[nodiscard]] int dof() const { return model_.dof(); }

  /// {name, dof, bodies: [{name, parent, joint, lower, upper, shapes, visual_meshes}],
  ///  base_shapes, base_visual_meshes, end_effector: {body, offset}}; shapes {kind, size, pose
  ///  [x y z qw qx qy qz] in the body frame}; a "mesh" shape (a collision hull, and every visual
  ///  mesh) also has vertices [x y z ...] [m], triangles [i j k ...] (at most kMaxMeshTriangles)
  ///  and source_triangles (how many the model has).
  [[nodiscard]] nlohmann::json description() const;

  /// [[x, y, z, qw, qx, qy, qz] per body] in the base frame at q, then the end effector's
  /// frame last; null when q does not have dof() finite entries.
  nlohmann::json frames(const std::vector<double>& q);

  /// [x, y, z] of the end effector at q (q must have dof() entries).
  Eigen::Vector3d end_effector_position(const std::vector<double>& q);

  /// {"type": "trajectory", id, version, duration, knots_q, ee_path: [[x,y,z], ...]}: the
  /// planned path as the end effector will draw it (sampled along the interpolation).
  nlohmann::json trajectory_json(const arm_msgs::reference_trajectory_t& m);

 private:
  model::Model model_;
  model::Data data_;
};

/// The knots of a reference_trajectory_t in the controller's form (for sample_trajectory);
/// empty when the message is inconsistent (sizes, non-increasing t).
std::vector<controller::TrajectoryKnot> trajectory_knots(const arm_msgs::reference_trajectory_t& m);

}  // namespace arm::viewer
