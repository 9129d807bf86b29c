#include "arm/planner/objective_wire.hpp"

#include <fmt/format.h>

#include <cmath>

#include "arm/messages/wire_reader.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/refusal_t.hpp"

namespace arm::planner::wire {
namespace {

using arm_msgs::refusal_t;
using arm_msgs::task_objective_t;
using messages::wire::fingerprint;
using messages::wire::fits;
using messages::wire::Reader;

// Smallest encodings: an obstacle_t (id, name >= 5 bytes, shape, position, quaternion, dims) and
// an objective_term_t (kind, space, label >= 5 bytes, weight, num_params).
constexpr std::int64_t kObstacleMinBytes = 4 + 5 + 4 + 3 * 8 + 4 * 8 + 3 * 8;
constexpr std::int64_t kTermMinBytes = 4 + 4 + 5 + 8 + 4;

bool finite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

Converted fail(int code, std::string field, std::string text) {
  Converted c;
  c.error = {code, std::move(field), std::move(text)};
  return c;
}

// The part task_objective_t and planner_request_t share: num_joints, q_goal, goal_position,
// goal_quaternion, tool_link, tool_point, num_obstacles, obstacles. False when the walk must
// stop: with `bad` set, a count that cannot fit; without, a buffer too short to tell.
bool goal_and_obstacles(Reader& r, std::optional<std::string>& bad) {
  std::int32_t n = 0;
  if (!r.i32(n)) return false;
  if ((bad = fits("num_joints", n, 8, r))) return false;
  if (!r.skip(n * 8 + 3 * 8 + 4 * 8) || !r.string() || !r.skip(3 * 8)) return false;
  std::int32_t obstacles = 0;
  if (!r.i32(obstacles)) return false;
  if ((bad = fits("num_obstacles", obstacles, kObstacleMinBytes, r))) return false;
  for (std::int32_t i = 0; i < obstacles; ++i) {
    if (!r.skip(4) || !r.string() || !r.skip(4 + 3 * 8 + 4 * 8 + 3 * 8)) return false;
  }
  return true;
}

}  // namespace

std::optional<std::string> objective_counts_problem(const void* data, int size) {
  Reader r{static_cast<const unsigned char*>(data), size};
  if (auto bad = fingerprint(r, task_objective_t::getHash())) return bad;
  // header (3 int64), objective_id, version, plan_request_id, goal_kind
  if (!r.skip(3 * 8 + 8 + 4 + 8 + 4)) return std::nullopt;
  std::optional<std::string> bad;
  if (!goal_and_obstacles(r, bad)) return bad;
  std::int32_t terms = 0;
  if (!r.i32(terms)) return std::nullopt;
  if ((bad = fits("num_terms", terms, kTermMinBytes, r))) return bad;
  for (std::int32_t i = 0; i < terms; ++i) {
    std::int32_t np = 0;
    if (!r.skip(8) || !r.string() || !r.skip(8) || !r.i32(np)) return std::nullopt;
    if ((bad = fits(fmt::format("terms[{}].num_params", i), np, 8, r))) return bad;
    if (!r.skip(np * 8)) return std::nullopt;
  }
  return std::nullopt;
}

std::optional<std::string> request_counts_problem(const void* data, int size) {
  Reader r{static_cast<const unsigned char*>(data), size};
  if (auto bad = fingerprint(r, arm_msgs::planner_request_t::getHash())) return bad;
  // header (3 int64), request_id, method, execute (1 byte)
  if (!r.skip(3 * 8 + 8) || !r.string() || !r.skip(1)) return std::nullopt;
  std::int32_t n = 0;
  if (!r.i32(n)) return std::nullopt;
  if (auto bad = fits("num_start_joints", n, 8, r)) return bad;
  if (!r.skip(n * 8 + 4)) return std::nullopt;  // q_start, goal_kind
  std::optional<std::string> bad;
  if (!goal_and_obstacles(r, bad)) return bad;
  std::int32_t params = 0;
  if (!r.i32(params)) return std::nullopt;
  return fits("num_params", params, 5 + 8, r);
}

std::optional<task::Obstacle> obstacle_from_message(const arm_msgs::obstacle_t& m) {
  if (m.shape < arm_msgs::obstacle_t::SHAPE_SPHERE ||
      m.shape > arm_msgs::obstacle_t::SHAPE_CYLINDER)
    return std::nullopt;
  task::Obstacle o;
  o.id = m.id;
  o.name = m.name;
  o.shape = static_cast<task::Obstacle::Shape>(m.shape);
  o.pose = Eigen::Isometry3d::Identity();
  o.pose.translation() = Eigen::Vector3d(m.position[0], m.position[1], m.position[2]);
  // Not normalised here: validate() refuses a quaternion that is not of unit norm.
  const Eigen::Quaterniond quat(m.quaternion[0], m.quaternion[1], m.quaternion[2], m.quaternion[3]);
  o.pose.linear() =
      quat.norm() > 0.0 ? quat.normalized().toRotationMatrix() : Eigen::Matrix3d::Identity();
  o.dims = Eigen::Vector3d(m.dims[0], m.dims[1], m.dims[2]);
  return o;
}

std::optional<FieldError> obstacles_from_messages(const std::vector<arm_msgs::obstacle_t>& in,
                                                  int count, std::vector<task::Obstacle>& out) {
  for (int i = 0; i < count; ++i) {
    const auto& src = in[static_cast<std::size_t>(i)];
    if (!finite(src.position, 3) || !finite(src.quaternion, 4) || !finite(src.dims, 3)) {
      return FieldError{refusal_t::REASON_NOT_FINITE, fmt::format("obstacles[{}]", i),
                        "a value is NaN or infinite"};
    }
    auto obstacle = obstacle_from_message(src);
    if (!obstacle) {
      return FieldError{refusal_t::REASON_UNKNOWN_CODE, fmt::format("obstacles[{}].shape", i),
                        fmt::format("code {}", src.shape)};
    }
    out.push_back(std::move(*obstacle));
  }
  return std::nullopt;
}

arm_msgs::obstacle_t obstacle_to_message(const task::Obstacle& o) {
  arm_msgs::obstacle_t m;
  m.id = o.id;
  m.name = o.name;
  m.shape = static_cast<std::int32_t>(o.shape);
  const Eigen::Vector3d p = o.pose.translation();
  const Eigen::Quaterniond quat(o.pose.rotation());
  for (int i = 0; i < 3; ++i) {
    m.position[i] = p[i];
    m.dims[i] = o.dims[i];
  }
  m.quaternion[0] = quat.w();
  m.quaternion[1] = quat.x();
  m.quaternion[2] = quat.y();
  m.quaternion[3] = quat.z();
  return m;
}

Converted objective_from_message(const task_objective_t& m, const model::Model& model) {
  const int n = model.dof();
  if (m.objective_id <= 0 || m.version < 0) {
    return fail(refusal_t::REASON_OUT_OF_RANGE, "objective_id",
                "objective_id must be > 0 and version >= 0");
  }
  if (m.goal_kind < task_objective_t::GOAL_NONE ||
      m.goal_kind > task_objective_t::GOAL_JOINT_AND_TASK_POSITION) {
    return fail(refusal_t::REASON_UNKNOWN_CODE, "goal_kind", fmt::format("code {}", m.goal_kind));
  }
  const bool joint_goal = m.goal_kind == task_objective_t::GOAL_JOINT ||
                          m.goal_kind == task_objective_t::GOAL_JOINT_AND_TASK_POSITION;
  if (m.num_joints != (joint_goal ? n : 0)) {
    return fail(
        refusal_t::REASON_SIZE_MISMATCH, "num_joints",
        fmt::format("{} goal joints for goal kind {} on robot '{}' ({} joints): expected {}",
                    m.num_joints, m.goal_kind, model.name, n, joint_goal ? n : 0));
  }
  if (!finite(m.q_goal.data(), m.num_joints)) {
    return fail(refusal_t::REASON_NOT_FINITE, "q_goal", "a value is NaN or infinite");
  }
  if (!finite(m.goal_position, 3) || !finite(m.goal_quaternion, 4)) {
    return fail(refusal_t::REASON_NOT_FINITE, "goal_position", "a goal value is NaN or infinite");
  }
  if (!finite(m.tool_point, 3)) {
    return fail(refusal_t::REASON_NOT_FINITE, "tool_point", "a value is NaN or infinite");
  }
  task::Objective o;
  o.id = m.objective_id;
  o.version = m.version;
  o.goal_kind = static_cast<task::GoalKind>(m.goal_kind);
  o.q_goal = Eigen::Map<const Eigen::VectorXd>(m.q_goal.data(), m.num_joints);
  o.goal_position = Eigen::Vector3d(m.goal_position[0], m.goal_position[1], m.goal_position[2]);
  o.goal_orientation = Eigen::Quaterniond(m.goal_quaternion[0], m.goal_quaternion[1],
                                          m.goal_quaternion[2], m.goal_quaternion[3]);
  try {
    o.tool = task::tool_point(model, m.tool_link,
                              Eigen::Vector3d(m.tool_point[0], m.tool_point[1], m.tool_point[2]));
  } catch (const task::ObjectiveError& e) {
    return fail(refusal_t::REASON_UNKNOWN_NAME, "tool_link", e.what());
  }
  if (auto bad = obstacles_from_messages(m.obstacles, m.num_obstacles, o.obstacles)) {
    Converted c;
    c.error = *bad;
    return c;
  }
  for (int i = 0; i < m.num_terms; ++i) {
    const auto& src = m.terms[static_cast<std::size_t>(i)];
    const std::string field = fmt::format("terms[{}]", i);
    if (src.kind < arm_msgs::objective_term_t::TERM_ENDPOINT_QUADRATIC ||
        src.kind > arm_msgs::objective_term_t::TERM_JOINT_LIMIT) {
      return fail(refusal_t::REASON_UNKNOWN_CODE, field + ".kind",
                  fmt::format("code {}", src.kind));
    }
    if (src.space != arm_msgs::objective_term_t::SPACE_TASK &&
        src.space != arm_msgs::objective_term_t::SPACE_JOINT) {
      return fail(refusal_t::REASON_UNKNOWN_CODE, field + ".space",
                  fmt::format("code {}", src.space));
    }
    if (!std::isfinite(src.weight) || !finite(src.params.data(), src.num_params)) {
      return fail(refusal_t::REASON_NOT_FINITE, field, "weight or a param is NaN or infinite");
    }
    task::Term t;
    t.kind = static_cast<task::TermKind>(src.kind);
    t.space = static_cast<task::Space>(src.space);
    t.label = src.label;
    t.weight = src.weight;
    t.params = src.params;
    o.terms.push_back(std::move(t));
  }
  try {
    validate(o, model);
  } catch (const task::ObjectiveError& e) {
    return fail(refusal_t::REASON_OUT_OF_RANGE, "terms", e.what());
  }
  Converted c;
  c.objective = std::move(o);
  return c;
}

void objective_to_message(const task::Objective& o, const std::string& tool_link,
                          const Eigen::Vector3d& tool_offset, task_objective_t& m) {
  m.objective_id = o.id;
  m.version = o.version;
  m.plan_request_id = 0;
  m.goal_kind = static_cast<std::int32_t>(o.goal_kind);
  m.num_joints = static_cast<std::int32_t>(o.q_goal.size());
  m.q_goal.assign(o.q_goal.data(), o.q_goal.data() + o.q_goal.size());
  for (int i = 0; i < 3; ++i) {
    m.goal_position[i] = o.goal_position[i];
    m.tool_point[i] = tool_offset[i];
  }
  m.goal_quaternion[0] = o.goal_orientation.w();
  m.goal_quaternion[1] = o.goal_orientation.x();
  m.goal_quaternion[2] = o.goal_orientation.y();
  m.goal_quaternion[3] = o.goal_orientation.z();
  m.tool_link = tool_link;
  m.num_obstacles = static_cast<std::int32_t>(o.obstacles.size());
  m.obstacles.clear();
  for (const task::Obstacle& ob : o.obstacles) m.obstacles.push_back(obstacle_to_message(ob));
  m.num_terms = static_cast<std::int32_t>(o.terms.size());
  m.terms.clear();
  for (const task::Term& t : o.terms) {
    arm_msgs::objective_term_t term;
    term.kind = static_cast<std::int32_t>(t.kind);
    term.space = static_cast<std::int32_t>(t.space);
    term.label = t.label;
    term.weight = t.weight;
    term.num_params = static_cast<std::int32_t>(t.params.size());
    term.params = t.params;
    m.terms.push_back(std::move(term));
  }
}

}  // namespace arm::planner::wire
