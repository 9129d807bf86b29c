// The robot model: a const description of a kinematic tree of rigid bodies.
//
// Style after Pinocchio and MuJoCo: a Model is an immutable description, a Data (data.hpp) is
// the mutable workspace, and free functions (dynamics.hpp, kinematics.hpp) compute with both.
// Eigen only: no bus types and no physics-engine types appear in this interface.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace arm::model {

/// Error raised by loaders and by functions given inputs of the wrong size or non-finite values.
/// The message names what is wrong and where (file, key, joint).
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class JointType { kRevolute, kPrismatic };

/// Inertial parameters of one rigid body, expressed in its body frame.
struct Inertial {
  double mass = 0.0;                                      ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          ///< [m] centre of mass, body frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  ///< [kg m^2] about the COM, body axes
};

/// A shape fixed to a body: a primitive (URDF <box>, <cylinder>, <sphere>) or a mesh (URDF
/// <mesh>, read by the loader; model/README.md, "Meshes"). In Body::collision a mesh is the
/// convex hull of its vertices (a convex Bullet shape can only hold a convex set); in
/// Body::visual it is the triangles as read.
struct Shape {
  enum class Kind { kBox, kCylinder, kSphere, kMesh };
  Kind kind = Kind::kSphere;
  /// Box: full extents x, y, z [m]. Cylinder: radius, length along local z, 0 [m].
  /// Sphere: radius, 0, 0 [m]. Mesh: the URDF <mesh scale> [-], already applied to `vertices`.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< shape frame in body frame
  /// Mesh only: vertices in the shape frame [m] (scaled). A collision mesh holds the vertices
  /// of its convex hull; a visual mesh, the file's vertices.
  std::vector<Eigen::Vector3d> vertices;
  /// Mesh only: triangles as indices into `vertices` (a hull's faces counter-clockwise seen
  /// from outside; a visual mesh's in the file's order).
  std::vector<Eigen::Vector3i> triangles;
  std::string mesh_file;  ///< Mesh only: the file it was read from (the URI resolved)
};

/// Radius [m] of a sphere about the shape frame's origin that holds the shape.
[[nodiscard]] double bounding_radius(const Shape& shape);

/// The joint that moves a body relative to its parent. At q = 0 the body frame equals the
/// joint frame `origin` (given in the parent body frame); q rotates about or slides along
/// `axis`, which is a unit vector in the body frame. Positive q is right-handed about the axis.
struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lower = -std::numeric_limits<double>::infinity();          ///< [rad] or [m]
  double upper = std::numeric_limits<double>::infinity();           ///< [rad] or [m]
  double velocity_limit = std::numeric_limits<double>::infinity();  ///< [rad/s] or [m/s]
  double effort_limit = std::numeric_limits<double>::infinity();    ///< [N m] or [N]
};

/// One moving rigid body and the joint that moves it.
struct Body {
  std::string name;
  int parent = -1;  ///< index of the parent body; -1 is the fixed base
  Joint joint;
  Inertial inertial;
  std::vector<Shape> collision;  ///< in this body's frame
  std::vector<Shape> visual;     ///< URDF <visual> shapes, this body's frame (drawing only)
};

/// A named frame rigidly attached to a body (every URDF link, including links merged away
/// through fixed joints, and the end effector).
struct Frame {
  std::string name;
  int body = -1;                                             ///< -1: attached to the base
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();  ///< frame in body frame
};

/// A robot: bodies in topological order (a parent's index is below its children's), body i is
/// moved by joint coordinate q[i], so dof() == bodies.size().
struct Model {
  std::string name;
  std::vector<Body> bodies;
  std::vector<Frame> frames;
  std::vector<Shape> base_collision;         ///< shapes fixed to the base, base frame
  std::vector<Shape> base_visual;            ///< visual shapes fixed to the base, base frame
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< [m/s^2] base frame
  int end_effector = 0;                      ///< index into frames

  [[nodiscard]] int dof() const { return static_cast<int>(bodies.size()); }
  [[nodiscard]] const Frame& end_effector_frame() const { return frames.at(end_effector); }
  /// Index of the frame with this name; throws ModelError naming the robot if there is none.
  [[nodiscard]] int frame_index(const std::string& frame_name) const;
  /// Index of the joint with this name; throws ModelError if there is none.
  [[nodiscard]] int joint_index(const std::string& joint_name) const;
};

/// Throws ModelError unless the model is well formed: topological order, unit axes, positive
/// masses, inertia tensors that a rigid body can have, finite numbers, a valid end effector.
void validate(const Model& model);

}  // namespace arm::model
