// Task encoding (seed section 4): objective functions on the arm's configuration space,
// eps~(q) = eps(g(q)), with analytic gradients, for the gradient law of sec. 4.2.2.
//
// Style after Pinocchio and MuJoCo: `Objective` is a const description (what a
// task_objective_t carries, validated), `ObjectiveData` is the workspace (allocated once per
// objective and thread), and `evaluate` is a free function that fills it. No bus types here:
// planner/wire converts task_objective_t to and from `Objective`.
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
#include "arm/planner/obstacle.hpp"

namespace arm::planner {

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
/// spaced at most `spacing` apart along the longest axis, radius covering the cross-section),
/// so that a clearance from these spheres is a clearance from the link shapes. Bodies without
/// shapes get one point of radius 0 at their origin.
std::vector<ArmPoint> control_points(const model::Model& model, double spacing = 0.05);

enum class GoalKind { kNone = 0, kJoint = 1, kTaskPosition = 2, kTaskPose = 3, kJointAndTaskPosition = 4 };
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
  Eigen::VectorXd q_goal;                                     ///< [rad], dof entries for joint goals
  Eigen::Vector3d goal_position = Eigen::Vector3d::Zero();    ///< [m] y_d, base frame
  Eigen::Quaterniond goal_orientation = Eigen::Quaterniond::Identity();
  ArmPoint tool;  ///< the tool point y = g(q); build with tool_point()
  std::vector<Obstacle> obstacles;
  std::vector<Term> terms;
};

/// The tool point: `offset` in the frame named `frame` ("" = the model's end effector).
/// Throws ObjectiveError naming the frame if the model has none of that name.
ArmPoint tool_point(const model::Model& model, const std::string& frame,
                    const Eigen::Vector3d& offset);

/// Throws ObjectiveError unless the objective can be evaluated on this model: goal fields
/// sized and finite for its kind, at least one term, every weight finite and >= 0, every
/// term's params sized, finite and in range for its kind, obstacle ids that exist, dims > 0,
/// unit quaternions.
void validate(const Objective& objective, const model::Model& model);

/// The workspace of evaluate(). Construct once per (model, objective); evaluate allocates
/// nothing after that.
struct ObjectiveData {
  ObjectiveData(const model::Model& model, const Objective& objective);

  double value = 0.0;         ///< eps~(q) [J]
  Eigen::VectorXd gradient;   ///< D_q eps~(q)^T [J/rad], dof entries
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
  std::vector<ArmPoint> points;  ///< tool point first, then control_points(model)
  Eigen::MatrixXd point_jacobian;
};

/// Evaluates eps~(q) and its gradient; fills and returns `data.value`. q must have dof finite
/// entries (ObjectiveError otherwise). The objective must have passed validate().
double evaluate(const model::Model& model, const Objective& objective, ObjectiveData& data,
                const Eigen::VectorXd& q);

/// Rimon-Koditschek navigation function guarantee: true if the objective's obstacles, as
/// spheres of bounding_radius(), form a valid sphere world for the TERM_NAVIGATION term (every
/// obstacle inside the workspace sphere, obstacles pairwise disjoint, the goal in the free
/// space) and kappa is at least the sufficient bound the implementation computes; otherwise false
/// with the reason. The guarantee is for the tool point as a point in task space; composed with
/// the arm's kinematics it also needs Dg(q) of full rank along the way, which no sphere-world
/// check can promise.
struct NavigationCheck {
  bool guaranteed = false;
  std::string reason;
  double kappa = 0.0;            ///< the term's kappa
  double kappa_sufficient = 0.0; ///< a kappa above which the guarantee holds (NaN if none)
};
NavigationCheck check_navigation(const Objective& objective, const model::Model& model);

}  // namespace arm::planner
