#include "requests.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "arm/controller/control_law.hpp"
#include "arm/launch/scenario.hpp"
#include "arm/messages/node_support.hpp"

namespace arm::requests {

using arm_msgs::arm_state_t;

std::int64_t new_request_id() {
  return 1 + static_cast<std::int64_t>(messages::random_session_id() % 1000000000);
}

std::int64_t stamp_utime(const arm_state_t* newest_state) {
  if (newest_state != nullptr && (newest_state->arm_flags & arm_state_t::ARM_FLAG_LOCKSTEP) != 0)
    return newest_state->utime;
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

arm_msgs::controller_select_t make_selection(int action, const std::string& law,
                                             const std::vector<std::string>& gains,
                                             std::int64_t apply_at_utime) {
  arm_msgs::controller_select_t m{};
  m.request_id = new_request_id();
  m.action = action;
  m.law_name = law;
  controller::ParameterValues values;
  for (const auto& g : gains) {
    const std::string bad = launch::parse_gain(g, values);
    if (!bad.empty()) throw RequestError(bad);
  }
  for (const auto& [name, vs] : values) {  // a repeated name keeps its values in order
    for (const double v : vs) {
      m.param_names.push_back(name);
      m.param_values.push_back(v);
    }
  }
  m.num_params = static_cast<std::int32_t>(m.param_names.size());
  m.apply_at_utime = apply_at_utime;
  m.mac_length = 0;
  return m;
}

arm_msgs::reference_trajectory_t make_set_point(const std::vector<double>& q,
                                                const arm_state_t& state) {
  if (static_cast<int>(q.size()) != state.num_joints) {
    throw RequestError(fmt::format("set-point has {} values but the arm has {} joints", q.size(),
                                   state.num_joints));
  }
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i])) throw RequestError(fmt::format("set-point[{}] is not finite", i));
  }
  arm_msgs::reference_trajectory_t m{};
  m.trajectory_id = messages::random_session_id();
  m.version = 0;
  m.plan_request_id = 0;
  m.start_utime = 0;
  m.interpolation = arm_msgs::reference_trajectory_t::INTERP_HOLD;
  m.qd_norm_bound = 0.0;
  m.num_joints = state.num_joints;
  m.joint_names = state.joint_names;
  arm_msgs::reference_knot_t k{};
  k.t = 0.0;
  k.num_joints = state.num_joints;
  k.q = q;
  k.qd.assign(q.size(), 0.0);
  k.qdd.assign(q.size(), 0.0);
  m.knots = {k};
  m.num_knots = 1;
  return m;
}

arm_msgs::obstacle_t make_obstacle(const std::string& shape, const std::vector<double>& v, int id,
                                   const std::string& name) {
  using O = arm_msgs::obstacle_t;
  const std::size_t want = shape == "sphere" ? 4 : shape == "box" ? 6 : shape == "cylinder" ? 5 : 0;
  if (want == 0 || v.size() != want) {
    throw RequestError(
        fmt::format("obstacle '{}': use sphere:x,y,z,r | box:x,y,z,sx,sy,sz | "
                    "cylinder:x,y,z,r,length [m, base frame]",
                    name));
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]))
      throw RequestError(fmt::format("obstacle '{}': value {} is not finite", name, i));
    if (i >= 3 && !(v[i] > 0.0))
      throw RequestError(fmt::format("obstacle '{}': size {} must be > 0", name, v[i]));
  }
  O o{};
  o.id = id;
  o.name = name;
  o.quaternion[0] = 1.0;
  o.quaternion[1] = o.quaternion[2] = o.quaternion[3] = 0.0;
  o.dims[0] = o.dims[1] = o.dims[2] = 0.0;
  for (std::size_t i = 0; i < 3; ++i) o.position[i] = v[i];
  o.shape = shape == "sphere" ? int{O::SHAPE_SPHERE}
            : shape == "box"  ? int{O::SHAPE_BOX}
                              : int{O::SHAPE_CYLINDER};
  for (std::size_t i = 3; i < v.size(); ++i) o.dims[i - 3] = v[i];
  return o;
}

arm_msgs::obstacle_t parse_obstacle(const std::string& text, int id) {
  const auto colon = text.find(':');
  const std::string shape = text.substr(0, colon);
  std::vector<double> v;
  if (colon != std::string::npos) {
    const std::string rest = text.substr(colon + 1);
    std::size_t at = 0;
    while (at <= rest.size()) {
      const std::size_t comma = rest.find(',', at);
      const std::string item =
          rest.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
      try {
        std::size_t used = 0;
        v.push_back(std::stod(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        throw RequestError(fmt::format("obstacle '{}': '{}' is not a number", text, item));
      }
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
  }
  return make_obstacle(shape, v, id, text);
}

arm_msgs::planner_request_t make_goal_request(const GoalRequest& g) {
  using R = arm_msgs::planner_request_t;
  R m{};
  m.request_id = new_request_id();
  m.method = g.method;
  m.execute = !g.plan_only;
  m.num_start_joints = 0;
  if (!g.position.empty() && g.position.size() != 3)
    throw RequestError(
        fmt::format("goal: the position has {} values; give x,y,z [m]", g.position.size()));
  if (g.position.empty() && g.q.empty()) throw RequestError("goal: give x,y,z or --joint q1,...");
  for (const double x : g.position) {
    if (!std::isfinite(x)) throw RequestError("goal: the position is not finite");
  }
  for (const double x : g.q) {
    if (!std::isfinite(x)) throw RequestError("goal: a joint goal value is not finite");
  }
  if (!(g.time_limit > 0.0) || !std::isfinite(g.time_limit))
    throw RequestError("goal: the time limit must be a finite number > 0");
  m.goal_kind = !g.position.empty() && !g.q.empty() ? int{R::GOAL_JOINT_AND_TASK_POSITION}
                : !g.position.empty()               ? int{R::GOAL_TASK_POSITION}
                                                    : int{R::GOAL_JOINT};
  m.num_joints = static_cast<std::int32_t>(g.q.size());
  m.q_goal = g.q;
  for (std::size_t i = 0; i < 3; ++i) {
    m.goal_position[i] = g.position.empty() ? 0.0 : g.position[i];
    m.tool_point[i] = 0.0;
  }
  m.goal_quaternion[0] = 1.0;
  m.goal_quaternion[1] = m.goal_quaternion[2] = m.goal_quaternion[3] = 0.0;
  m.tool_link = g.tool_link;
  m.obstacles = g.obstacles;
  m.num_obstacles = static_cast<std::int32_t>(m.obstacles.size());
  for (const auto& p : g.params) {
    const auto eq = p.find('=');
    if (eq == std::string::npos) throw RequestError(fmt::format("param '{}': use name=value", p));
    m.param_names.push_back(p.substr(0, eq));
    double value = 0.0;
    try {
      value = std::stod(p.substr(eq + 1));
    } catch (const std::exception&) {
      throw RequestError(fmt::format("param '{}': the value is not a number", p));
    }
    if (!std::isfinite(value))
      throw RequestError(fmt::format("param '{}': the value is not finite", p));
    m.param_values.push_back(value);
  }
  m.num_params = static_cast<std::int32_t>(m.param_names.size());
  m.time_limit = g.time_limit;
  return m;
}

arm_msgs::sim_control_t make_sim_control(int action, int steps) {
  using S = arm_msgs::sim_control_t;
  if (action != S::ACTION_PAUSE && action != S::ACTION_RESUME && action != S::ACTION_STEP &&
      action != S::ACTION_RESET) {
    throw RequestError(
        fmt::format("sim control: action {} is not pause, resume, step or reset", action));
  }
  if (action == S::ACTION_STEP && steps < 1)
    throw RequestError(fmt::format("step: {} steps; give at least 1", steps));
  S m{};
  m.request_id = new_request_id();
  m.action = action;
  m.step_count = action == S::ACTION_STEP ? steps : 0;
  m.num_joints = 0;
  m.payload_mass = 0.0;
  for (double& c : m.payload_com) c = 0.0;
  return m;
}

arm_msgs::sim_control_t make_payload(double mass, const std::array<double, 3>& com) {
  arm_msgs::sim_control_t m{};
  m.request_id = new_request_id();
  m.action = arm_msgs::sim_control_t::ACTION_SET_PAYLOAD;
  m.step_count = 0;
  m.num_joints = 0;
  m.payload_mass = mass;
  for (std::size_t k = 0; k < 3; ++k) m.payload_com[k] = com[k];
  return m;
}

std::vector<std::string> arm_flag_names(std::int32_t flags) {
  using S = arm_msgs::arm_state_t;
  static const std::pair<std::int32_t, const char*> names[] = {
      {S::ARM_FLAG_WATCHDOG_FALLBACK, "WATCHDOG_FALLBACK"},
      {S::ARM_FLAG_INVALID_COMMAND, "INVALID_COMMAND"},
      {S::ARM_FLAG_PAUSED, "PAUSED"},
      {S::ARM_FLAG_LOCKSTEP, "LOCKSTEP"},
      {S::ARM_FLAG_NO_COMMAND, "NO_COMMAND"},
      {S::ARM_FLAG_RESET, "RESET"},
      {S::ARM_FLAG_DISARMED, "DISARMED"}};
  std::vector<std::string> out;
  for (const auto& [bit, name] : names) {
    if ((flags & bit) != 0) out.emplace_back(name);
  }
  return out;
}

}  // namespace arm::requests
