// Task encoding (Koditschek (1987), sec. 4): objective functions on the arm's configuration space,
// eps~(q) = eps(g(q)), with analytic gradients, for the gradient law of sec. 4.2.2.
//
// Style after Pinocchio and MuJoCo: `Objective` is a const description (what a
// task_objective_t carries, validated), `ObjectiveData` is the workspace (allocated once per
// objective and thread), and `evaluate` is a free function that fills it. No bus types here:
// planner/io converts task_objective_t and YAML to and from `Objective`.
//
// Units: every term's value is an energy [J] (it is the potential in the gradient law's
// Lyapunov function v = eps~ + 1/2 q'^T M q'), so the gradient with respect to q is in [J/rad]
// (a joint torque [N m]) and with respect to a point of the arm in [J/m] (a force [N]).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "arm/model/data.hpp"
#include "arm/model/model.hpp"
#include "arm/task/obstacle.hpp"

namespace arm::task {

/// Raised for an objective that cannot be evaluated on a model. The message names the term
/// (index and label), the parameter and the reason, e.g. "term 2 (avoid): kind obstacle_firas:
/// params[1] (influence distance rho0) must be > 0, got -0.1".
class ObjectiveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A point fixed to a body of the arm, where task-space terms are evaluated. `radius` [m] is the
/// radius of the sphere about it that covers the arm locally (0 for the tool point):
/// obstacle distances are measured from that sphere's surface.
struct ArmPoint {
  int body = -1;  ///< index into model.bodies; -1 = the fixed base
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< [m] in the body frame
  double radius = 0.0;                               ///< [m]
  std::string label;
};

/// Spheres that cover every body's collision shapes (spheres: one; cylinders and boxes: spheres
/// spaced at most `spacing` apart along the longest axis, radius covering the cross-section;
/// a mesh's convex hull: as the box bounding its vertices in the shape frame),
/// so that a clearance from these spheres is a clearance from the link shapes. Bodies without
/// shapes get one point of radius 0 at their origin. The base's shapes are not covered (they do
/// not move, so no potential on them changes with q). Throws ObjectiveError unless spacing > 0.
std::vector<ArmPoint> control_points(const model::Model& model, double spacing = 0.05);

enum class GoalKind {
  kNone = 0,
  kJoint = 1,
  kTaskPosition = 2,
  kTaskPose = 3,
  kJointAndTaskPosition = 4
};
enum class Space { kTask = 1, kJoint = 2 };

/// Term kinds: the codes of objective_term_t.TERM_*, with the same formulas and params layout
/// (messages/objective_term_t.lcm is the reference for both). Obstacle terms take one more
/// optional param after those the message lists: which points they act on, 0 = the tool point
/// only, 1 = the tool point and every control point of the arm (the default).
enum class TermKind {
  kEndpointQuadratic = 1,  ///< eq. 19
  kObstacleNewton = 2,     ///< sec. 4.1.1 inverse-square potential
  kObstacleFiras = 3,      ///< Khatib 1986, influence distance rho0
  kCurveTrace = 4,         ///< sec. 4.1.2 shaping function
  kImpedance = 5,          ///< Hogan 1985, stiffness about a virtual position
  kNavigation = 6,         ///< Rimon and Koditschek 1992, sphere world
  kJointLimit = 7,         ///< barrier on the joint range
};

/// The kind's name as in messages ("endpoint_quadratic", "obstacle_firas", ...); "unknown"
/// for a value outside the enum.
const char* term_kind_name(TermKind kind);

struct Term {
  TermKind kind = TermKind::kEndpointQuadratic;
  Space space = Space::kTask;
  std::string label;
  double weight = 1.0;         ///< >= 0, unit per kind
  std::vector<double> params;  ///< layout per kind
};

/// The task: goal, tool point, obstacles and a weighted sum of terms (task_objective_t).
struct Objective {
  std::int64_t id = 0;
  int version = 0;
  GoalKind goal_kind = GoalKind::kNone;
  Eigen::VectorXd q_goal;                                   ///< [rad], dof entries for joint goals
  Eigen::Vector3d goal_position = Eigen::Vector3d::Zero();  ///< [m] y_d, base frame
  Eigen::Quaterniond goal_orientation = Eigen::Quaterniond::Identity();
  ArmPoint tool;  ///< the tool point y = g(q); build with tool_point()
  std::vector<Obstacle> obstacles;
  std::vector<Term> terms;
};

/// The tool point: `offset` in the frame named `frame` ("" = the model's end effector).
/// Throws ObjectiveError naming the frame if the model has none of that name.
ArmPoint tool_point(const model::Model& model, const std::string& frame,
                    const Eigen::Vector3d& offset);

/// A point named by a frame of the model and an offset in that frame [m].
struct FramePoint {
  std::string frame;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

/// The inverse of tool_point(): a frame on the point's body (the first with an identity offset,
/// else the first) and the point's offset in it, so that tool_point(model, f.frame, f.offset)
/// gives the point back. Throws ObjectiveError if no frame of the model is on that body.
FramePoint frame_point(const model::Model& model, const ArmPoint& point);

/// Throws ObjectiveError unless the objective can be evaluated on this model: goal fields
/// sized and finite for its kind, at least one term, every weight finite and >= 0, every
/// term's params sized, finite and in range for its kind, obstacle ids that exist, dims > 0,
/// unit quaternions.
void validate(const Objective& objective, const model::Model& model);

/// The workspace of evaluate(). Construct once per (model, objective); evaluate allocates
/// nothing after that. The constructor calls validate() (so it throws ObjectiveError for an
/// objective that cannot be evaluated) and resolves obstacle ids once.
struct ObjectiveData {
  ObjectiveData(const model::Model& model, const Objective& objective);

  double value = 0.0;        ///< eps~(q) [J]
  Eigen::VectorXd gradient;  ///< D_q eps~(q)^T [J/rad], dof entries
  /// D_y eps at the tool point from the terms that act on it [J/m]; NaN when no term does.
  Eigen::Vector3d task_gradient;
  Eigen::Vector3d tool_position;  ///< y = g(q) [m], base frame
  Eigen::MatrixXd tool_jacobian;  ///< 3 x dof position Jacobian Dg(q) of the tool point [m/rad]
  /// |y - y_d| [m] for a task goal, |q - q_goal| [rad] for a joint goal, NaN without a goal.
  double goal_error = std::numeric_limits<double>::quiet_NaN();
  /// Smallest distance from any control sphere to any obstacle surface [m]; +inf without obstacles.
  double clearance = std::numeric_limits<double>::infinity();
  std::vector<double> term_values;  ///< value of each term [J], in terms order

  // Scratch (implementation detail).
  model::Data model_data;
  /// The tool point first, then control_points(model) if the objective has obstacles.
  std::vector<ArmPoint> points;
  Eigen::MatrixXd point_jacobian;  ///< 3 x dof scratch (the tool point's, before the copy)
  std::vector<Eigen::Vector3d> point_position;  ///< [m] base frame, per point
  /// surface_distance of point p to obstacle o at index p * obstacles + o (centre distances,
  /// not yet minus the point's radius).
  std::vector<SurfaceDistance> distance;
  /// Per term: the obstacle index its id selects, -1 = all (obstacle terms only).
  std::vector<int> term_obstacle;
  /// Per body: summed force [N] of the point terms on its points and their moment about the
  /// base origin [N m], base frame; then (after the backward pass) summed over the subtree.
  std::vector<Eigen::Vector3d> body_force;
  std::vector<Eigen::Vector3d> body_moment;
};

/// Evaluates eps~(q) and its gradient; fills and returns `data.value`. q must have dof finite
/// entries (ObjectiveError otherwise). The objective must have passed validate().
double evaluate(const model::Model& model, const Objective& objective, ObjectiveData& data,
                const Eigen::VectorXd& q);

/// The terms that act on the tool point (every kind but joint-space quadratic and joint-limit
/// terms; obstacle terms on the tool point only) evaluated with the tool point at y, without an
/// arm: returns their summed value [J] and sets `gradient` to D_y [J/m]. For planners and
/// tests (a point in a sphere world). Allocates nothing; the objective must have passed
/// validate() (obstacle ids are looked up by a linear scan).
double evaluate_point(const Objective& objective, const Eigen::Vector3d& y,
                      Eigen::Vector3d& gradient);

/// Rimon-Koditschek navigation function guarantee: true if the objective's obstacles, as
/// spheres of bounding_radius(), form a valid sphere world for the (first) TERM_NAVIGATION term
/// (every obstacle inside the workspace sphere, obstacles pairwise disjoint, the goal in the
/// free space), kappa is at least the sufficient value computed here, and no other term with a
/// weight > 0 is summed with it; otherwise false with the reason. kappa_sufficient is
/// NUMERICAL (Rimon and Koditschek prove one exists but give no closed form to check): the
/// smallest kappa in 1, 2, 4, ..., 1024 for which descent from a dense set of free starts finds
/// no local minimum other than the goal (navigation.cpp); a search, not a proof. Takes ~20 ms.
/// The guarantee is for the tool point as a point in task space; composed with the arm's
/// kinematics it also needs Dg(q) of full rank along the way, which no sphere-world check can
/// promise.
struct NavigationCheck {
  bool guaranteed = false;
  std::string reason;
  double kappa = 0.0;  ///< the term's kappa
  /// The numerical sufficient kappa; NaN if none was found or the world is not a sphere world.
  double kappa_sufficient = 0.0;
};
NavigationCheck check_navigation(const Objective& objective, const model::Model& model);

}  // namespace arm::task
