// Bus messages as the JSON the viewer page reads: one object per message, "type" names it.
// Field names are the .lcm fields'; units are theirs (times also as seconds, "t"). Non-finite
// numbers become null (nlohmann's rule), which the page draws as gaps.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/obstacle_t.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/provenance_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/task_objective_t.hpp"

namespace arm::viewer {

/// The JSON text for the page; invalid UTF-8 from the bus (a name, a reason) is replaced, not
/// thrown on.
std::string to_text(const nlohmann::json& j);

/// A 64-bit id (a sender id, a session) as the page reads it: a decimal string, since
/// JavaScript's numbers hold 53 bits and would round ids the bus draws at random.
nlohmann::json id_json(std::int64_t id);

/// The names of the set ARM_FLAG_* bits, e.g. ["PAUSED", "LOCKSTEP"].
nlohmann::json arm_flag_names(int flags);

/// {"type": "state", "t" [s sim], q, qd, tau_applied, tau_measured, flags, watchdog, counters,
/// session_nonce (16 hex digits)}.
nlohmann::json state_json(const arm_msgs::arm_state_t& s);
/// The state's contact points for the page: link, what it touches ("obstacle", "link", "base"),
/// position, normal, depth, normal force and force (base frame, SI units), at most num_contacts.
nlohmann::json contacts_json(const arm_msgs::arm_state_t& s);
/// The active law's parameters in their own shapes, from controller_status_t's expanded
/// names: [{name, shape, values}] in the order first named; shape "scalar" (values [x]),
/// "vector" ("name[j]": values [x0, ..]), "diagonal" ("name[i,j]" zero off the diagonal: the
/// diagonal [d0, ..]) or "matrix" (values: rows). A missing entry is null.
nlohmann::json gains_json(const std::vector<std::string>& names, const std::vector<double>& values);

/// {"type": "status", law, lifecycle (name), params {name: value} (flat, as on the bus),
/// gains (gains_json), swaps, refused, ...}.
nlohmann::json status_json(const arm_msgs::controller_status_t& c);
/// {"type": "lyapunov", v, vdot_measured, vdot_predicted, error_norm, error_bound, ...}.
nlohmann::json lyapunov_json(const arm_msgs::lyapunov_report_t& l);
nlohmann::json refusal_json(const arm_msgs::refusal_t& r);
/// {"type": "provenance", writer, run_mode, version, revision, build_type, scenario,
/// scenario_path, scenario_sha256, robot, robot_path, robot_sha256, actuators_assumed}: what
/// ran, from a log's first event (no file texts).
nlohmann::json provenance_json(const arm_msgs::provenance_t& p);
nlohmann::json plan_status_json(const arm_msgs::plan_status_t& p);
/// {id, name, shape: "sphere"|"box"|"cylinder", position, quaternion, dims}.
nlohmann::json obstacle_json(const arm_msgs::obstacle_t& o);
/// {"type": "task", source, goal_kind, goal_position (or null), q_goal, obstacles}: what a
/// planner request or a task objective asks for (the goal and obstacles the page draws).
nlohmann::json task_json(const arm_msgs::planner_request_t& r);
nlohmann::json task_json(const arm_msgs::task_objective_t& o);

}  // namespace arm::viewer
