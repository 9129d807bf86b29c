// The objective's description: kind names, the tool point and validate(), whose messages name
// the term (index and label), the parameter (index and meaning) and the reason.
#include "arm/task/objective.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>
#include <string>

#include "terms.hpp"

namespace arm::task {

const char* term_kind_name(TermKind kind) {
  switch (kind) {
    case TermKind::kEndpointQuadratic:
      return "endpoint_quadratic";
    case TermKind::kObstacleNewton:
      return "obstacle_newton";
    case TermKind::kObstacleFiras:
      return "obstacle_firas";
    case TermKind::kCurveTrace:
      return "curve_trace";
    case TermKind::kImpedance:
      return "impedance";
    case TermKind::kNavigation:
      return "navigation";
    case TermKind::kJointLimit:
      return "joint_limit";
  }
  return "unknown";
}

ArmPoint tool_point(const model::Model& model, const std::string& frame,
                    const Eigen::Vector3d& offset) {
  if (!offset.allFinite()) {
    throw ObjectiveError(fmt::format("tool point offset ({}, {}, {}) is not finite", offset.x(),
                                     offset.y(), offset.z()));
  }
  int index = model.end_effector;
  if (!frame.empty()) {
    try {
      index = model.frame_index(frame);
    } catch (const model::ModelError&) {
      throw ObjectiveError(
          fmt::format("tool frame '{}' is not a frame of robot '{}'", frame, model.name));
    }
  }
  const model::Frame& f = model.frames.at(static_cast<std::size_t>(index));
  ArmPoint p;
  p.body = f.body;
  p.offset = f.offset * offset;
  p.radius = 0.0;
  p.label = "tool";
  return p;
}

FramePoint frame_point(const model::Model& model, const ArmPoint& point) {
  const model::Frame* chosen = nullptr;
  for (const auto& f : model.frames) {
    if (f.body != point.body) continue;
    if (f.offset.isApprox(Eigen::Isometry3d::Identity())) {
      chosen = &f;
      break;
    }
    if (chosen == nullptr) chosen = &f;
  }
  if (chosen == nullptr) {
    throw ObjectiveError(fmt::format("robot '{}' has no frame on body {} (the tool point's)",
                                     model.name, point.body));
  }
  return {chosen->name, chosen->offset.inverse() * point.offset};
}

namespace {

constexpr double kUnitTolerance = 1e-6;  // |norm - 1| for quaternions, |R^T R - I| for poses

bool has_task_goal(GoalKind g) {
  return g == GoalKind::kTaskPosition || g == GoalKind::kTaskPose ||
         g == GoalKind::kJointAndTaskPosition;
}
bool has_joint_goal(GoalKind g) {
  return g == GoalKind::kJoint || g == GoalKind::kJointAndTaskPosition;
}

const char* goal_name(GoalKind g) {
  switch (g) {
    case GoalKind::kNone:
      return "none";
    case GoalKind::kJoint:
      return "joint";
    case GoalKind::kTaskPosition:
      return "task_position";
    case GoalKind::kTaskPose:
      return "task_pose";
    case GoalKind::kJointAndTaskPosition:
      return "joint_and_task_position";
  }
  return "unknown";
}

// Checks one term; throws with "term i (label): kind k: ..." in front of the reason.
class TermChecker {
 public:
  TermChecker(const Objective& objective, std::size_t index)
      : objective_(objective), term_(objective.terms[index]) {
    prefix_ = term_.label.empty() ? fmt::format("term {}", index)
                                  : fmt::format("term {} ({})", index, term_.label);
  }

  [[noreturn]] void fail(const std::string& reason) const {
    throw ObjectiveError(
        fmt::format("{}: kind {}: {}", prefix_, term_kind_name(term_.kind), reason));
  }

  void count(std::size_t lo, std::size_t hi, const char* layout) const {
    const std::size_t n = term_.params.size();
    if (n < lo || n > hi) {
      const std::string want = lo == hi ? fmt::format("{}", lo) : fmt::format("{} or {}", lo, hi);
      fail(fmt::format("expects {} params ({}), got {}", want, layout, n));
    }
  }

  [[nodiscard]] double param(std::size_t i, const char* name) const {
    const double v = term_.params[i];
    if (!std::isfinite(v)) fail(fmt::format("params[{}] ({}) is not finite: {}", i, name, v));
    return v;
  }
  void positive(std::size_t i, const char* name) const {
    const double v = param(i, name);
    if (!(v > 0.0)) fail(fmt::format("params[{}] ({}) must be > 0, got {}", i, name, v));
  }
  void non_negative(std::size_t i, const char* name) const {
    const double v = param(i, name);
    if (!(v >= 0.0)) fail(fmt::format("params[{}] ({}) must be >= 0, got {}", i, name, v));
  }
  void at_least(std::size_t i, const char* name, double lo) const {
    const double v = param(i, name);
    if (!(v >= lo)) fail(fmt::format("params[{}] ({}) must be >= {}, got {}", i, name, lo, v));
  }
  void below_param(std::size_t i, const char* name, std::size_t j, const char* other) const {
    if (!(term_.params[i] < term_.params[j])) {
      fail(fmt::format("params[{}] ({}) must be < params[{}] ({}) = {}, got {}", i, name, j, other,
                       term_.params[j], term_.params[i]));
    }
  }
  [[nodiscard]] int integer(std::size_t i, const char* name) const {
    const double v = param(i, name);
    if (v != std::round(v) || std::abs(v) > 1e6) {
      fail(fmt::format("params[{}] ({}) must be an integer, got {}", i, name, v));
    }
    return static_cast<int>(v);
  }
  void obstacle_id(std::size_t i) const {
    const int id = integer(i, "obstacle id");
    if (id == -1) return;
    for (const Obstacle& o : objective_.obstacles) {
      if (o.id == id) return;
    }
    fail(fmt::format("params[{}] (obstacle id) = {} is not the id of any of the {} obstacles", i,
                     id, objective_.obstacles.size()));
  }
  void points_flag(std::size_t i) const {
    if (term_.params.size() <= i) return;
    const int v = integer(i, "points: 0 = tool point, 1 = all control points");
    if (v != 0 && v != 1) {
      fail(
          fmt::format("params[{}] (points: 0 = tool point, 1 = all control points) must be 0 or "
                      "1, got {}",
                      i, v));
    }
  }
  void needs_task_goal() const {
    if (!has_task_goal(objective_.goal_kind)) {
      fail(fmt::format("needs a task goal (goal_position y_d), but goal_kind is {}",
                       goal_name(objective_.goal_kind)));
    }
  }
  void needs_joint_goal() const {
    if (!has_joint_goal(objective_.goal_kind)) {
      fail(fmt::format("needs a joint goal (q_goal), but goal_kind is {}",
                       goal_name(objective_.goal_kind)));
    }
  }

  void check() const {
    if (!std::isfinite(term_.weight) || term_.weight < 0.0) {
      fail(fmt::format("weight must be finite and >= 0, got {}", term_.weight));
    }
    switch (term_.kind) {
      case TermKind::kEndpointQuadratic:
        count(0, 0, "none");
        if (term_.space == Space::kTask) {
          needs_task_goal();
        } else if (term_.space == Space::kJoint) {
          needs_joint_goal();
        } else {
          fail(fmt::format("space {} is neither SPACE_TASK (1) nor SPACE_JOINT (2)",
                           static_cast<int>(term_.space)));
        }
        break;
      case TermKind::kObstacleNewton:
        count(2, 3, "obstacle id, softening a [m], optional points flag");
        obstacle_id(0);
        non_negative(1, "softening length a");
        points_flag(detail::kNewtonPointsParam);
        break;
      case TermKind::kObstacleFiras:
        count(3, 4, "obstacle id, rho0 [m], rho_min [m], optional points flag");
        obstacle_id(0);
        positive(1, "influence distance rho0");
        positive(2, "rho_min");
        below_param(2, "rho_min", 1, "influence distance rho0");
        points_flag(detail::kFirasPointsParam);
        break;
      case TermKind::kCurveTrace: {
        if (term_.params.size() < 7) {
          fail(
              fmt::format("expects 7 + 2m params (alpha2, alpha3, quaternion w x y z, degree m, "
                          "a_2k, a_3k), got {}",
                          term_.params.size()));
        }
        non_negative(0, "alpha2");
        non_negative(1, "alpha3");
        const char* q_names[] = {"curve frame quaternion w", "curve frame quaternion x",
                                 "curve frame quaternion y", "curve frame quaternion z"};
        double norm2 = 0.0;
        for (std::size_t i = 2; i < 6; ++i) {
          const double v = param(i, q_names[i - 2]);
          norm2 += v * v;
        }
        if (std::abs(std::sqrt(norm2) - 1.0) > kUnitTolerance) {
          fail(
              fmt::format("params[2..5] (curve frame quaternion w, x, y, z) must have unit norm, "
                          "got norm {}",
                          std::sqrt(norm2)));
        }
        const int m = integer(6, "polynomial degree m");
        if (m < 0 || m > 16)
          fail(
              fmt::format("params[6] (polynomial degree m) must be in [0, 16], "
                          "got {}",
                          m));
        const std::size_t want = 7 + 2 * static_cast<std::size_t>(m);
        if (term_.params.size() != want) {
          fail(fmt::format("expects 7 + 2m = {} params for degree m = {}, got {}", want, m,
                           term_.params.size()));
        }
        for (std::size_t i = 7; i < want; ++i) {
          const bool second = i < 7 + static_cast<std::size_t>(m);
          const std::size_t k = second ? i - 6 : i - 6 - static_cast<std::size_t>(m);
          const std::string name = fmt::format("a_{}{}", second ? 2 : 3, k);
          (void)param(i, name.c_str());
        }
        needs_task_goal();
        break;
      }
      case TermKind::kImpedance:
        count(3, 6, "stiffness x y z [N/m], optional damping x y z [N s/m]");
        if (term_.params.size() != 3 && term_.params.size() != 6) {
          fail(
              fmt::format("expects 3 or 6 params (stiffness x y z [N/m], optional damping x y z "
                          "[N s/m]), got {}",
                          term_.params.size()));
        }
        non_negative(0, "stiffness x");
        non_negative(1, "stiffness y");
        non_negative(2, "stiffness z");
        if (term_.params.size() == 6) {
          non_negative(3, "damping x");
          non_negative(4, "damping y");
          non_negative(5, "damping z");
        }
        needs_task_goal();
        break;
      case TermKind::kNavigation:
        count(5, 5, "kappa, workspace radius r0 [m], workspace centre x y z [m]");
        at_least(0, "kappa", 1.0);
        positive(1, "workspace radius r0");
        (void)param(2, "workspace centre x");
        (void)param(3, "workspace centre y");
        (void)param(4, "workspace centre z");
        needs_task_goal();
        break;
      case TermKind::kJointLimit:
        count(2, 2, "influence distance s0 [rad], s_min [rad]");
        positive(0, "influence distance s0");
        positive(1, "s_min");
        below_param(1, "s_min", 0, "influence distance s0");
        break;
      default:
        throw ObjectiveError(
            fmt::format("{}: kind {} is not a TERM_* code", prefix_, static_cast<int>(term_.kind)));
    }
  }

 private:
  const Objective& objective_;
  const Term& term_;
  std::string prefix_;
};

void check_obstacle(const Obstacle& o, std::size_t index) {
  const std::string who = o.name.empty()
                              ? fmt::format("obstacle {} (id {})", index, o.id)
                              : fmt::format("obstacle {} (id {}, {})", index, o.id, o.name);
  int used = 0;
  switch (o.shape) {
    case Obstacle::Shape::kSphere:
      used = 1;
      break;
    case Obstacle::Shape::kBox:
      used = 3;
      break;
    case Obstacle::Shape::kCylinder:
      used = 2;
      break;
    default:
      throw ObjectiveError(
          fmt::format("{}: shape {} is not a SHAPE_* code", who, static_cast<int>(o.shape)));
  }
  for (int i = 0; i < used; ++i) {
    if (!std::isfinite(o.dims[i]) || !(o.dims[i] > 0.0)) {
      throw ObjectiveError(
          fmt::format("{}: dims[{}] must be finite and > 0, got {}", who, i, o.dims[i]));
    }
  }
  if (!o.pose.matrix().allFinite()) throw ObjectiveError(who + ": pose is not finite");
  const Eigen::Matrix3d r = o.pose.linear();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > kUnitTolerance ||
      r.determinant() < 0.0) {
    throw ObjectiveError(who +
                         ": orientation is not a rotation (the quaternion must have unit norm)");
  }
}

}  // namespace

void validate(const Objective& objective, const model::Model& model) {
  const int n = model.dof();
  const GoalKind g = objective.goal_kind;
  if (static_cast<int>(g) < 0 || static_cast<int>(g) > 4) {
    throw ObjectiveError(fmt::format("goal_kind {} is not a GOAL_* code", static_cast<int>(g)));
  }
  if (has_joint_goal(g)) {
    if (objective.q_goal.size() != n) {
      throw ObjectiveError(
          fmt::format("goal_kind {}: q_goal has {} entries but robot '{}' has {} "
                      "joints",
                      goal_name(g), objective.q_goal.size(), model.name, n));
    }
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(objective.q_goal[i])) {
        throw ObjectiveError(fmt::format("q_goal[{}] (joint '{}') is not finite: {}", i,
                                         model.bodies[static_cast<std::size_t>(i)].joint.name,
                                         objective.q_goal[i]));
      }
    }
  }
  if (has_task_goal(g) && !objective.goal_position.allFinite()) {
    throw ObjectiveError(fmt::format("goal_position ({}, {}, {}) is not finite",
                                     objective.goal_position.x(), objective.goal_position.y(),
                                     objective.goal_position.z()));
  }
  if (g == GoalKind::kTaskPose) {
    const double norm = objective.goal_orientation.coeffs().norm();
    if (!std::isfinite(norm) || std::abs(norm - 1.0) > kUnitTolerance) {
      throw ObjectiveError(
          fmt::format("goal_orientation must be a unit quaternion, got norm {}", norm));
    }
  }
  if (objective.tool.body < -1 || objective.tool.body >= n) {
    throw ObjectiveError(fmt::format("tool point body {} is not a body of robot '{}' ({} bodies)",
                                     objective.tool.body, model.name, n));
  }
  if (!objective.tool.offset.allFinite()) throw ObjectiveError("tool point offset is not finite");
  std::set<int> ids;
  for (std::size_t i = 0; i < objective.obstacles.size(); ++i) {
    const Obstacle& o = objective.obstacles[i];
    if (!ids.insert(o.id).second) {
      throw ObjectiveError(fmt::format("obstacle {}: id {} is used twice", i, o.id));
    }
    check_obstacle(o, i);
  }
  if (objective.terms.empty()) throw ObjectiveError("objective has no terms (at least 1 needed)");
  for (std::size_t i = 0; i < objective.terms.size(); ++i) {
    TermChecker(objective, i).check();
  }
}

}  // namespace arm::task
