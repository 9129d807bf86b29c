// Building a Model from a URDF file or a Denavit-Hartenberg table, and the robot files under
// launch/robots/ that name one of them plus the actuator data the plant needs.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "arm/model/model.hpp"

namespace arm::model {

/// Where the URDF loader finds the files of <mesh filename> (model/README.md, "Meshes").
struct MeshSearch {
  /// Relative mesh paths start here; empty: load_urdf_file uses the URDF's folder,
  /// load_urdf_string the current directory.
  std::filesystem::path base_dir;
  /// Directories for package://NAME/... (each the package folder NAME or a parent of it),
  /// searched before those of ROS_PACKAGE_PATH.
  std::vector<std::filesystem::path> package_path;
};

/// A URDF document (urdfdom). Fixed joints are merged into their parent body (inertia lumped,
/// shapes and frames carried over); continuous joints become revolute joints without limits;
/// floating and planar joints are refused. <collision> and <visual> geometry become
/// Body::collision and Body::visual; a <mesh> is read from its file (mesh.hpp) and, for a
/// collision shape, replaced by its convex hull. `end_effector` names a URDF link; empty means
/// the last link of the tree. `source` names the document in error messages.
Model load_urdf_string(const std::string& xml, const std::string& end_effector,
                       const std::string& source, const MeshSearch& meshes = {});
Model load_urdf_file(const std::filesystem::path& path, const std::string& end_effector = "",
                     const MeshSearch& meshes = {});

/// A standard Denavit-Hartenberg table (Koditschek (1987)'s 3.1.2 convention:
/// i-1 F_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)), YAML, see launch/robots/puma560_dh.yaml.
/// Each row's COM and inertia are given in DH frame i. The end effector is DH frame n.
Model load_dh_file(const std::filesystem::path& path);

/// Actuator data for one joint, from a robot file. Optional parts are absent when not given.
struct MotorSpec {
  double torque_constant = 0.0;      ///< K_tau [N m / A]
  double back_emf_constant = 0.0;    ///< K_b [V s / rad]
  double armature_resistance = 0.0;  ///< R_a [ohm]
  double armature_inductance = 0.0;  ///< L_a [H]
  double rotor_inertia = 0.0;        ///< J_m [kg m^2], motor side
};
struct TransmissionSpec {
  double stiffness = 0.0;  ///< K_t [N m / rad], joint side
  double damping = 0.0;    ///< B_t [N m s / rad], joint side
};
struct FrictionSpec {
  double viscous = 0.0;            ///< [N m s / rad]
  double coulomb_positive = 0.0;   ///< [N m] for q' > 0
  double coulomb_negative = 0.0;   ///< [N m] magnitude for q' < 0
  double stiction = 0.0;           ///< breakaway [N m]
  double stribeck_velocity = 0.0;  ///< [rad/s]
};
struct LimitSpec {
  std::optional<double> voltage;  ///< [V]
  std::optional<double> current;  ///< [A]
  std::optional<double> torque;   ///< [N m], joint side
};
struct ActuatorSpec {
  std::string joint;
  double gear_ratio = 1.0;  ///< motor angle / joint angle [-]
  std::optional<MotorSpec> motor;
  std::optional<TransmissionSpec> transmission;
  std::optional<FrictionSpec> friction;
  LimitSpec limits;
};

/// A robot file: the model and one ActuatorSpec per joint, in joint order.
struct RobotDescription {
  Model model;
  std::vector<ActuatorSpec> actuators;
  std::filesystem::path file;              ///< the robot file as found (a .yaml, or a bare .urdf)
  std::filesystem::path description_file;  ///< the URDF or DH table the model came from
  std::string description;
  /// True when the actuator data are not sourced but the defaults for a bare URDF
  /// (load_robot on a .urdf); every report marks such a robot ASSUMED.
  bool actuators_assumed = false;
};

/// Loads a robot file. `name_or_path` is a path to a .yaml file, the name of a robot in one of
/// `search_dirs` (`<dir>/<name>.yaml`), or a path to a bare .urdf: its model with default
/// actuator data (an ideal torque source per joint, gear ratio 1, no motor, rigid, no friction,
/// torque limit = the URDF's <limit effort>), `actuators_assumed` set. Errors name the file and
/// the key (for a URDF, the loader's errors).
RobotDescription load_robot(const std::string& name_or_path,
                            const std::vector<std::filesystem::path>& search_dirs);

/// The data directory of an installed copy, `<prefix>/share/lyapunov-arm`, when the running
/// program is `<prefix>/bin/<tool>` and that directory exists; nullopt in the build tree.
std::optional<std::filesystem::path> installed_share_dir();

/// Where tools look for robot files, in order: `extra_dir` (if not empty), the directory in the
/// environment variable ARM_ROBOTS_PATH (if set), the installed robots
/// (`installed_share_dir()/robots`) when the program runs from an install, else the source
/// tree's launch/robots/.
std::vector<std::filesystem::path> robot_search_path(const std::string& extra_dir);

/// Names of the robots (`*.yaml` files with a `model` key) in the search directories.
std::vector<std::string> list_robots(const std::vector<std::filesystem::path>& search_dirs);

}  // namespace arm::model
