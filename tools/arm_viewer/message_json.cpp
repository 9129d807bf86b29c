#include "message_json.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "requests.hpp"

namespace arm::viewer {

using nlohmann::json;

namespace {

constexpr double kMicro = 1e-6;

const char* lifecycle_name(int s) {
  using C = arm_msgs::controller_status_t;
  switch (s) {
    case C::STATE_INACTIVE:
      return "INACTIVE";
    case C::STATE_ACTIVE:
      return "ACTIVE";
    case C::STATE_SWAPPING:
      return "SWAPPING";
    case C::STATE_FAULT:
      return "FAULT";
    case C::STATE_STALE:
      return "STALE";
    default:
      return "UNKNOWN";
  }
}

const char* guard_name(int g) {
  using C = arm_msgs::controller_status_t;
  switch (g) {
    case C::GUARD_OFF:
      return "off";
    case C::GUARD_WATCHING:
      return "watching";
    case C::GUARD_TRIPPED:
      return "TRIPPED";
    default:
      return "unknown";
  }
}

const char* result_name(int r) {
  using C = arm_msgs::controller_status_t;
  switch (r) {
    case C::RESULT_NONE:
      return "none";
    case C::RESULT_ACCEPTED:
      return "accepted";
    case C::RESULT_VALIDATED:
      return "validated";
    case C::RESULT_REFUSED:
      return "refused";
    case C::RESULT_SCHEDULED:
      return "scheduled";
    default:
      return "unknown";
  }
}

const char* certificate_name(int s) {
  using L = arm_msgs::lyapunov_report_t;
  switch (s) {
    case L::CERT_CERTIFIED:
      return "certified";
    case L::CERT_NO_CERTIFICATE:
      return "no certificate";
    case L::CERT_VIOLATED:
      return "VIOLATED";
    default:
      return "unknown";
  }
}

const char* plan_result_name(int r) {
  using P = arm_msgs::plan_status_t;
  switch (r) {
    case P::RESULT_SUCCESS:
      return "success";
    case P::RESULT_START_IN_COLLISION:
      return "start in collision";
    case P::RESULT_GOAL_IN_COLLISION:
      return "goal in collision";
    case P::RESULT_GOAL_UNREACHABLE:
      return "goal unreachable";
    case P::RESULT_TIMEOUT:
      return "timeout";
    case P::RESULT_INVALID_REQUEST:
      return "invalid request";
    case P::RESULT_IN_PROGRESS:
      return "in progress";
    default:
      return "unknown";
  }
}

template <typename Msg>
json task_common(const Msg& m, const char* source) {
  json obstacles = json::array();
  for (const auto& o : m.obstacles) obstacles.push_back(obstacle_json(o));
  const bool has_position = m.goal_kind == Msg::GOAL_TASK_POSITION ||
                            m.goal_kind == Msg::GOAL_TASK_POSE ||
                            m.goal_kind == Msg::GOAL_JOINT_AND_TASK_POSITION;
  return {{"type", "task"},
          {"source", source},
          {"goal_kind", m.goal_kind},
          {"goal_position", has_position
                                ? json(std::vector<double>(m.goal_position, m.goal_position + 3))
                                : json(nullptr)},
          {"q_goal", m.q_goal},
          {"obstacles", std::move(obstacles)}};
}

// "kp" -> (kp, -1, -1); "kp[3]" -> (kp, 3, -1); "K[1,2]" -> (K, 1, 2). Anything else (an
// index that is not a whole number) stays a plain name.
struct GainKey {
  std::string name;
  int row = -1;
  int col = -1;
};

GainKey gain_key(const std::string& full) {
  const auto open = full.find('[');
  if (open == std::string::npos || open == 0 || full.back() != ']') return {full};
  const std::string inside = full.substr(open + 1, full.size() - open - 2);
  const auto comma = inside.find(',');
  const auto index = [](const std::string& t) {
    if (t.empty() || t.size() > 6 || t.find_first_not_of("0123456789") != std::string::npos)
      return -1;
    return std::stoi(t);
  };
  const int row = index(inside.substr(0, comma));
  const int col = comma == std::string::npos ? 0 : index(inside.substr(comma + 1));
  if (row < 0 || col < 0) return {full};
  return {full.substr(0, open), row, comma == std::string::npos ? -1 : col};
}

}  // namespace

json gains_json(const std::vector<std::string>& names, const std::vector<double>& values) {
  struct Gain {
    GainKey first;
    std::map<std::pair<int, int>, double> entries;  // (row, col) -> value
  };
  std::vector<Gain> order;
  std::map<std::string, std::size_t> where;
  const std::size_t n = std::min(names.size(), values.size());
  for (std::size_t i = 0; i < n; ++i) {
    GainKey k = gain_key(names[i]);
    // A name seen with a different kind of index is its own entry, under its full name.
    const auto it = where.find(k.name);
    if (it != where.end() && ((order[it->second].first.row < 0) != (k.row < 0) ||
                              (order[it->second].first.col < 0) != (k.col < 0)))
      k = {names[i]};
    const auto [at, fresh] = where.emplace(k.name, order.size());
    if (fresh) order.push_back({k, {}});
    order[at->second].entries[{k.row, k.col}] = values[i];
  }
  json out = json::array();
  for (const Gain& g : order) {
    json values_json = json::array();
    std::string shape;
    if (g.first.row < 0) {
      shape = "scalar";
      values_json.push_back(g.entries.begin()->second);
    } else if (g.first.col < 0) {
      shape = "vector";
      int next = 0;
      for (const auto& [rc, v] : g.entries) {
        for (; next < rc.first; ++next) values_json.push_back(nullptr);  // a missing index
        values_json.push_back(v);
        ++next;
      }
    } else {
      int dim = 0;
      for (const auto& [rc, v] : g.entries) dim = std::max({dim, rc.first + 1, rc.second + 1});
      const auto at = [&](int r, int c) {
        const auto e = g.entries.find({r, c});
        return e == g.entries.end() ? std::numeric_limits<double>::quiet_NaN() : e->second;
      };
      bool diagonal = g.entries.size() == static_cast<std::size_t>(dim) * dim;
      for (int r = 0; r < dim && diagonal; ++r)
        for (int c = 0; c < dim && diagonal; ++c) diagonal = r == c || at(r, c) == 0.0;
      shape = diagonal ? "diagonal" : "matrix";
      for (int r = 0; r < dim; ++r) {
        if (diagonal) {
          values_json.push_back(at(r, r));
          continue;
        }
        json row = json::array();
        for (int c = 0; c < dim; ++c) row.push_back(at(r, c));
        values_json.push_back(std::move(row));
      }
    }
    out.push_back({{"name", g.first.name}, {"shape", shape}, {"values", std::move(values_json)}});
  }
  return out;
}

std::string to_text(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

json id_json(std::int64_t id) { return std::to_string(id); }

json arm_flag_names(int flags) { return requests::arm_flag_names(flags); }

// The state's contact points: what the page draws (a point and a force arrow each).
json contacts_json(const arm_msgs::arm_state_t& s) {
  json out = json::array();
  const auto n = std::min(static_cast<std::size_t>(std::max(s.num_contacts, 0)), s.contacts.size());
  for (std::size_t k = 0; k < n; ++k) {
    const arm_msgs::contact_t& c = s.contacts[k];
    const char* other = c.other_kind == arm_msgs::contact_t::OTHER_OBSTACLE ? "obstacle"
                        : c.other_kind == arm_msgs::contact_t::OTHER_LINK   ? "link"
                        : c.other_kind == arm_msgs::contact_t::OTHER_BASE   ? "base"
                                                                            : "unknown";
    out.push_back({{"link", c.link},
                   {"other_kind", other},
                   {"other", c.other},
                   {"position", {c.position[0], c.position[1], c.position[2]}},
                   {"normal", {c.normal[0], c.normal[1], c.normal[2]}},
                   {"depth", c.depth},
                   {"normal_force", c.normal_force},
                   {"force", {c.force[0], c.force[1], c.force[2]}}});
  }
  return out;
}

json state_json(const arm_msgs::arm_state_t& s) {
  using S = arm_msgs::arm_state_t;
  return {{"type", "state"},
          {"t", static_cast<double>(s.sim_utime) * kMicro},
          {"utime", s.utime},
          {"sender_id", id_json(s.sender_id)},
          {"seq", s.seq},
          {"step", s.step_count},
          {"joint_names", s.joint_names},
          {"q", s.q},
          {"qd", s.qd},
          {"tau_applied", s.tau_applied},
          {"tau_measured", s.tau_measured},
          {"joint_flags", s.joint_flags},
          {"arm_flags", s.arm_flags},
          {"flags", arm_flag_names(s.arm_flags)},
          {"watchdog", (s.arm_flags & S::ARM_FLAG_WATCHDOG_FALLBACK) != 0},
          {"paused", (s.arm_flags & S::ARM_FLAG_PAUSED) != 0},
          {"lockstep", (s.arm_flags & S::ARM_FLAG_LOCKSTEP) != 0},
          {"watchdog_trips", s.num_watchdog_trips},
          {"commands_applied", s.num_commands_applied},
          {"commands_refused", s.num_commands_refused},
          // 64 bits do not fit a JavaScript number: the page gets the nonce as hex text.
          {"session_nonce", fmt::format("{:016x}", static_cast<std::uint64_t>(s.session_nonce))},
          {"contacts", contacts_json(s)}};
}

json status_json(const arm_msgs::controller_status_t& c) {
  json params = json::object();
  const auto n = std::min({static_cast<std::size_t>(std::max(c.num_params, 0)),
                           c.param_names.size(), c.param_values.size()});
  for (std::size_t i = 0; i < n; ++i) params[c.param_names[i]] = c.param_values[i];
  json gains = gains_json({c.param_names.begin(), c.param_names.begin() + static_cast<long>(n)},
                          {c.param_values.begin(), c.param_values.begin() + static_cast<long>(n)});
  return {{"type", "status"},
          {"utime", c.utime},
          {"sender_id", id_json(c.sender_id)},
          {"lifecycle", lifecycle_name(c.lifecycle_state)},
          {"law", c.active_law},
          {"note", c.note},
          {"params", std::move(params)},
          {"gains", std::move(gains)},
          {"swaps", c.num_swaps},
          {"refused", c.num_refused},
          {"last_refusal_reason", c.last_refusal_reason},
          {"last_request_id", c.last_request_id},
          {"last_request_sender_id", id_json(c.last_request_sender_id)},
          {"last_request_result", result_name(c.last_request_result)},
          {"scheduled", c.num_scheduled},
          {"trajectory_id", c.active_trajectory_id},
          {"trajectory_start_utime", c.active_trajectory_start_utime},
          {"objective_id", c.active_objective_id},
          {"cycles", c.num_cycles},
          {"commands_sent", c.num_commands_sent},
          {"states_missed", c.num_states_missed},
          {"inputs_refused", c.num_inputs_refused},
          {"v", c.v},
          {"vdot", c.vdot},
          {"guard", guard_name(c.guard_state)},
          {"guard_law", c.guard_law},
          {"guard_reason", c.guard_reason},
          {"guard_trip_t", static_cast<double>(c.guard_trip_utime) * kMicro}};
}

json lyapunov_json(const arm_msgs::lyapunov_report_t& l) {
  return {{"type", "lyapunov"},
          {"utime", l.utime},
          {"law", l.law_name},
          {"citation", l.citation},
          {"state_seq", l.state_seq},
          {"v_unit", l.v_unit},
          {"v", l.v},
          {"vdot_measured", l.vdot_measured},
          {"vdot_predicted", l.vdot_predicted},
          {"vdot_tolerance", l.vdot_tolerance},
          {"error_norm", l.error_norm},
          {"error_bound", l.error_bound},
          {"decay_rate", l.decay_rate},
          {"ultimate_bound", l.ultimate_bound},
          {"q_desired", l.q_desired},
          {"certificate", certificate_name(l.status)},
          {"reason", l.reason}};
}

json refusal_json(const arm_msgs::refusal_t& r) {
  return {{"type", "refusal"},     {"node", r.node_name},
          {"channel", r.channel},  {"type_name", r.type_name},
          {"field", r.field},      {"reason_code", r.reason_code},
          {"reason", r.reason},    {"offending_sender_id", id_json(r.offending_sender_id)},
          {"count", r.num_refused}};
}

json provenance_json(const arm_msgs::provenance_t& p) {
  return {{"type", "provenance"},
          {"writer", p.writer},
          {"run_mode", p.run_mode},
          {"version", p.project_version},
          {"revision", p.source_revision},
          {"build_type", p.build_type},
          {"scenario", p.scenario_name},
          {"scenario_path", p.scenario_path},
          {"scenario_sha256", p.scenario_sha256},
          {"robot", p.robot_name},
          {"robot_path", p.robot_path},
          {"robot_sha256", p.robot_sha256},
          {"actuators_assumed", p.actuators_assumed != 0}};
}

json plan_status_json(const arm_msgs::plan_status_t& p) {
  return {{"type", "plan_status"},
          {"request_id", p.request_id},
          {"request_sender_id", id_json(p.request_sender_id)},
          {"result", plan_result_name(p.result)},
          {"method", p.method},
          {"reason", p.reason},
          {"time_spent", p.time_spent},
          {"executed", p.executed},
          {"trajectory_id", p.trajectory_id},
          {"objective_id", p.objective_id}};
}

json obstacle_json(const arm_msgs::obstacle_t& o) {
  using O = arm_msgs::obstacle_t;
  const char* shape = o.shape == O::SHAPE_SPHERE     ? "sphere"
                      : o.shape == O::SHAPE_BOX      ? "box"
                      : o.shape == O::SHAPE_CYLINDER ? "cylinder"
                                                     : "unknown";
  return {{"id", o.id},
          {"name", o.name},
          {"shape", shape},
          {"position", std::vector<double>(o.position, o.position + 3)},
          {"quaternion", std::vector<double>(o.quaternion, o.quaternion + 4)},
          {"dims", std::vector<double>(o.dims, o.dims + 3)}};
}

json task_json(const arm_msgs::planner_request_t& r) {
  json j = task_common(r, "planner_request");
  j["method"] = r.method;
  j["request_id"] = r.request_id;
  return j;
}

json task_json(const arm_msgs::task_objective_t& o) {
  json j = task_common(o, "objective");
  j["objective_id"] = o.objective_id;
  return j;
}

}  // namespace arm::viewer
