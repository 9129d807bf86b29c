// armctl's commands (commands.hpp).
#include "commands.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "arm/controller/registry.hpp"
#include "arm/launch/scenario.hpp"
#include "arm/messages/command_line.hpp"
#include "arm/model/loaders.hpp"
#include "arm/planner/objective_file.hpp"
#include "arm/planner/objective_wire.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/task_objective_t.hpp"

namespace arm::armctl {

namespace {

std::string lifecycle_name(int s) {
  switch (s) {
    case controller_status_t::STATE_INACTIVE:
      return "INACTIVE";
    case controller_status_t::STATE_ACTIVE:
      return "ACTIVE";
    case controller_status_t::STATE_SWAPPING:
      return "SWAPPING";
    case controller_status_t::STATE_FAULT:
      return "FAULT";
    case controller_status_t::STATE_STALE:
      return "STALE";
    default:
      return fmt::format("state {}", s);
  }
}

std::string result_name(int r) {
  switch (r) {
    case controller_status_t::RESULT_NONE:
      return "none";
    case controller_status_t::RESULT_ACCEPTED:
      return "accepted";
    case controller_status_t::RESULT_VALIDATED:
      return "validated";
    case controller_status_t::RESULT_REFUSED:
      return "refused";
    case controller_status_t::RESULT_SCHEDULED:
      return "scheduled";
    default:
      return fmt::format("result {}", r);
  }
}

std::string arm_flags(int f) {
  const std::vector<std::string> names = arm::requests::arm_flag_names(f);
  return names.empty() ? "none" : fmt::format("{}", fmt::join(names, "|"));
}

std::string numbers(const std::vector<double>& v) {
  std::string out;
  for (double x : v) out += fmt::format("{}{:.4g}", out.empty() ? "" : ", ", x);
  return "[" + out + "]";
}

void print_state(const Bus& bus) {
  const arm_state_t& s = *bus.state;
  fmt::print(
      "{}: plant session {}, t = {:.3f} s sim (step {}), {}, flags {}; commands applied {} / "
      "refused {}, watchdog trips {}, last command seq {} from {}\n  q  {}\n  qd {}\n",
      bus.channel("ARM_STATE"), s.sender_id, static_cast<double>(s.sim_utime) * 1e-6, s.step_count,
      (s.arm_flags & arm_state_t::ARM_FLAG_LOCKSTEP) != 0 ? "lockstep" : "realtime",
      arm_flags(s.arm_flags), s.num_commands_applied, s.num_commands_refused, s.num_watchdog_trips,
      s.last_command_seq, s.last_command_sender_id, numbers(s.q), numbers(s.qd));
  std::string tau;
  for (std::size_t j = 0; j < s.tau_applied.size(); ++j) {
    tau += fmt::format("{}{:.4g}{}", j ? ", " : "", s.tau_applied[j],
                       s.joint_flags[j] != 0 ? fmt::format(" (flags {})", s.joint_flags[j]) : "");
  }
  fmt::print("  tau_applied [{}] N m\n", tau);
}

void print_status(const Bus& bus) {
  const controller_status_t& c = *bus.status;
  std::string params;
  for (int i = 0; i < c.num_params; ++i) {
    params += fmt::format("{}{}={:.4g}", i ? " " : "", c.param_names[static_cast<std::size_t>(i)],
                          c.param_values[static_cast<std::size_t>(i)]);
  }
  fmt::print(
      "{}: controller session {}, {} law {}{}; swaps {}, selections refused {}{}; last request "
      "{} from {}: {}; scheduled {}; cycles {}, commands sent {}, states missed {}, inputs "
      "refused {}; V = {:.4g}, V' = {:.4g}\n",
      bus.channel("CONTROLLER_STATUS"), c.sender_id, lifecycle_name(c.lifecycle_state),
      c.active_law.empty() ? "none" : c.active_law, c.note.empty() ? "" : " (" + c.note + ")",
      c.num_swaps, c.num_refused,
      c.last_refusal_reason.empty() ? "" : " (last: " + c.last_refusal_reason + ")",
      c.last_request_id, c.last_request_sender_id, result_name(c.last_request_result),
      c.num_scheduled, c.num_cycles, c.num_commands_sent, c.num_states_missed, c.num_inputs_refused,
      c.v, c.vdot);
  if (!params.empty()) fmt::print("  parameters: {}\n", params);
  if (c.guard_state == controller_status_t::GUARD_WATCHING) {
    fmt::print("  certificate guard: watching (swaps to {} if it trips)\n", c.guard_law);
  } else if (c.guard_state == controller_status_t::GUARD_TRIPPED) {
    std::string hold;
    for (std::size_t j = 0; j < c.guard_hold_q.size(); ++j)
      hold += fmt::format("{}{:.4g}", j ? ", " : "", c.guard_hold_q[j]);
    fmt::print("  certificate guard: TRIPPED at t = {:.4f} s: {}; {} holds q = [{}] rad\n",
               static_cast<double>(c.guard_trip_utime) * 1e-6, c.guard_reason, c.guard_law, hold);
  }
}

// Waits until the controller's status shows what armctl sent (`taken`) or a node refuses a
// message of armctl's session (printed; returns false); throws if neither comes in --timeout.
bool await_taken(Bus& bus, const std::function<bool()>& taken, const std::string& what) {
  auto refusal = [&]() -> const refusal_t* {
    for (const auto& r : bus.refusals) {
      if (r.offending_sender_id == bus.session()) return &r;
    }
    return nullptr;
  };
  const bool answered = bus.wait([&] { return taken() || refusal() != nullptr; }, bus.timeout());
  if (const refusal_t* r = refusal()) {
    fmt::print("{}: refused by {}: {}{}\n", bus.channel("REFUSAL"), r->node_name,
               r->field.empty() ? "" : r->field + ": ", r->reason);
    return false;
  }
  if (!answered) {
    throw Failure(kSilent, fmt::format("the controller did not report {} in {} within {} s "
                                       "(--timeout)",
                                       what, bus.channel("CONTROLLER_STATUS"), bus.timeout()));
  }
  return true;
}

}  // namespace

int cmd_laws(const std::string& only, const arm::controller::Registry& registry) {
  if (!only.empty() && !registry.contains(only)) {
    std::string known;
    for (const auto& n : registry.names()) known += (known.empty() ? "" : ", ") + n;
    throw Failure(kUsage, fmt::format("unknown law '{}'; known laws: {} (a plugin's law needs its "
                                      "--plugin)",
                                      only, known));
  }
  for (const auto& name : registry.names()) {
    if (!only.empty() && name != only) continue;
    const auto law = registry.create(name);
    fmt::print("{} ({}): {}\n", name, law->equation(), law->description());
    for (const auto& p : law->parameter_specs()) {
      const char* shape = p.shape == arm::controller::ParameterShape::kScalar     ? "scalar"
                          : p.shape == arm::controller::ParameterShape::kPerJoint ? "per joint"
                                                                                  : "matrix";
      const std::string range =
          fmt::format("{}{}, {}]", p.lower_exclusive ? "(" : "[", p.lower, p.upper);
      fmt::print("  {:<14} {:<10} [{}] default {}, range {}: {}\n", p.name, shape, p.unit,
                 p.default_value, range, p.description);
    }
  }
  return kDone;
}

int cmd_status(Bus& bus) {
  // Every process: the plant (ARM_STATE), the controller (CONTROLLER_STATUS, at its period).
  bus.wait([&] { return bus.state && bus.status; }, bus.timeout());
  if (!bus.state && !bus.status) {
    throw Failure(
        kSilent, fmt::format("nothing answered on {} or {} within {} s (--timeout): is the system "
                             "running, on this --lcm-url{}?",
                             bus.prefix().empty() ? "<prefix>/ARM_STATE" : bus.channel("ARM_STATE"),
                             bus.prefix().empty() ? "<prefix>/CONTROLLER_STATUS"
                                                  : bus.channel("CONTROLLER_STATUS"),
                             bus.timeout(), bus.prefix().empty() ? "" : " and --prefix"));
  }
  int rc = kDone;
  if (bus.state) {
    print_state(bus);
  } else {
    fmt::print("{}: nothing within {} s: no plant is running on this prefix\n",
               bus.channel("ARM_STATE"), bus.timeout());
    rc = kSilent;
  }
  if (bus.status) {
    print_status(bus);
  } else {
    fmt::print("{}: nothing within {} s: no controller is running on this prefix\n",
               bus.channel("CONTROLLER_STATUS"), bus.timeout());
    rc = kSilent;
  }
  if (bus.lyapunov) {
    const lyapunov_report_t& l = *bus.lyapunov;
    fmt::print(
        "{}: {} ({}), V = {:.4g} {}, V' measured {:.4g}, predicted {:.4g}, |e| = {:.4g}, {}{}\n",
        bus.channel("LYAPUNOV"), l.law_name, l.citation, l.v, l.v_unit, l.vdot_measured,
        l.vdot_predicted, l.error_norm,
        l.status == lyapunov_report_t::CERT_CERTIFIED  ? "certified"
        : l.status == lyapunov_report_t::CERT_VIOLATED ? "VIOLATED"
                                                       : "no certificate",
        l.reason.empty() ? "" : ": " + l.reason);
  }
  if (!bus.refusals.empty()) {
    fmt::print("{}: {} refusals while listening; newest: {} refused {} on {}: {}\n",
               bus.channel("REFUSAL"), bus.refusals.size(), bus.refusals.back().node_name,
               bus.refusals.back().type_name, bus.refusals.back().channel,
               bus.refusals.back().reason);
  }
  return rc;
}

// A selection: sent on CONTROLLER_SELECT, answered in CONTROLLER_STATUS (last_request_*).
int cmd_select(Bus& bus, int action, const std::string& law, const std::vector<std::string>& gains,
               std::optional<double> at, bool sim_clock) {
  controller_select_t m;
  try {
    m = arm::requests::make_selection(action, law, gains, 0);
  } catch (const arm::requests::RequestError& e) {
    throw Failure(kUsage, std::string("--") + e.what());
  }
  std::int64_t at_utime = 0;
  if (at) {
    // --at is sim time; the controller compares with the state clock (sim time in lockstep,
    // wall time in realtime): shift by the newest state's offset between the two.
    if (sim_clock) {
      // Lockstep: the state clock is sim time, so no state is needed (the request can be queued
      // before the plant starts, which makes the swap's cycle independent of start-up timing).
      at_utime = std::llround(*at * 1e6);
    } else {
      bus.need_state();
      at_utime = bus.state->utime - bus.state->sim_utime + std::llround(*at * 1e6);
    }
    if (bus.state && *at * 1e6 <= static_cast<double>(bus.state->sim_utime)) {
      fmt::print(stderr,
                 "armctl: note: t = {} s has passed (the plant is at {:.3f} s); the controller "
                 "applies it at the next state\n",
                 *at, static_cast<double>(bus.state->sim_utime) * 1e-6);
    }
    m.apply_at_utime = std::max<std::int64_t>(at_utime, 1);
  }
  std::optional<controller_status_t> answer, scheduled;
  bus.on_status = [&](const controller_status_t& s) {
    if (s.last_request_sender_id != bus.session() || s.last_request_id != m.request_id) return;
    if (s.last_request_result == controller_status_t::RESULT_SCHEDULED) {
      if (!scheduled) scheduled = s;
    } else if (!answer) {
      answer = s;
    }
  };
  if (bus.prefix().empty()) bus.need_state();  // find the arm first
  bus.publish("CONTROLLER_SELECT", m);
  const std::string ch_status = bus.channel("CONTROLLER_STATUS");
  // The answer to a scheduled request comes when the plant reaches its time: wait while the
  // states show that time has not come yet, then --timeout more.
  double quiet_since = arm::messages::steady_seconds();
  std::int64_t states = bus.states_seen;
  bool reported_schedule = false;
  while (!answer) {
    bus.wait(
        [&] {
          return answer.has_value() || (scheduled && !reported_schedule) ||
                 bus.states_seen != states;
        },
        0.05);
    if (scheduled && !reported_schedule) {
      reported_schedule = true;
      fmt::print("{}: request {} scheduled for t = {} s (controller holds {} scheduled)\n",
                 ch_status, m.request_id, *at, scheduled->num_scheduled);
      std::fflush(stdout);  // a script waiting for this line sees it now, not at exit
    }
    const bool waiting_for_time =
        at && scheduled && bus.state && bus.state->utime < at_utime && bus.states_seen != states;
    states = bus.states_seen;
    if (waiting_for_time) quiet_since = arm::messages::steady_seconds();
    if (!answer && arm::messages::steady_seconds() - quiet_since > bus.timeout()) {
      // A refusal of the message itself (malformed, too many scheduled) names our session.
      for (const auto& r : bus.refusals) {
        if (r.offending_sender_id == bus.session()) {
          fmt::print("{}: refused by {}: {}{}\n", bus.channel("REFUSAL"), r.node_name,
                     r.field.empty() ? "" : r.field + ": ", r.reason);
          return kRefused;
        }
      }
      throw Failure(
          kSilent, fmt::format("no answer to request {} on {} within {} s (--timeout){}: is the "
                               "controller running on this --lcm-url and --prefix?",
                               m.request_id, ch_status, bus.timeout(),
                               bus.statuses_seen == 0 ? "; no status at all was heard"
                                                      : "; statuses were heard, none answered it"));
    }
  }
  const controller_status_t& s = *answer;
  const double t = bus.state ? static_cast<double>(bus.state->sim_utime) * 1e-6 : NAN;
  if (s.last_request_result == controller_status_t::RESULT_REFUSED) {
    fmt::print("{}: request {} refused: {}\n", ch_status, m.request_id, s.last_refusal_reason);
    return kRefused;
  }
  fmt::print("{}: request {} {}: active law {}{}, {} swaps (plant at t = {:.3f} s)\n", ch_status,
             m.request_id, result_name(s.last_request_result),
             s.active_law.empty() ? "none" : s.active_law,
             s.lifecycle_state == controller_status_t::STATE_SWAPPING
                 ? fmt::format(" ({} takes over at the next state)", law)
                 : "",
             s.num_swaps, t);
  return kDone;
}

int cmd_set_point(Bus& bus, const std::vector<double>& q) {
  bus.need_state();
  const arm_state_t& st = *bus.state;
  reference_trajectory_t m;
  try {
    m = arm::requests::make_set_point(q, st);
  } catch (const arm::requests::RequestError& e) {
    throw Failure(kUsage, fmt::format("{} (on {})", e.what(), bus.channel("ARM_STATE")));
  }
  bus.publish("ARM_REFERENCE", m);
  // Taken when the controller's status names it as the trajectory in use.
  if (!await_taken(
          bus, [&] { return bus.status && bus.status->active_trajectory_id == m.trajectory_id; },
          "the new reference")) {
    return kRefused;
  }
  fmt::print("{}: set point {} in use (trajectory {})\n", bus.channel("CONTROLLER_STATUS"),
             numbers(q), m.trajectory_id);
  return kDone;
}

int cmd_goal(Bus& bus, GoalRequest cli) {
  arm_msgs::planner_request_t m;
  try {
    for (std::size_t i = 0; i < cli.obstacles.size(); ++i) {
      cli.request.obstacles.push_back(
          arm::requests::parse_obstacle(cli.obstacles[i], static_cast<int>(i) + 1));
    }
    m = arm::requests::make_goal_request(cli.request);
  } catch (const arm::requests::RequestError& e) {
    throw Failure(kUsage, e.what());
  }
  const arm::requests::GoalRequest& g = cli.request;
  if (bus.prefix().empty()) bus.need_state();
  bus.publish("PLANNER_REQUEST", m);
  const arm_msgs::plan_status_t* answer = nullptr;
  auto find = [&] {
    for (const auto& s : bus.plan_statuses) {
      if (s.request_id == m.request_id && s.request_sender_id == bus.session() &&
          s.result != arm_msgs::plan_status_t::RESULT_IN_PROGRESS)
        answer = &s;
    }
    return answer != nullptr;
  };
  if (!bus.wait(find, bus.timeout() + g.time_limit)) {
    throw Failure(kSilent, fmt::format("no answer on {} within {} s: is arm-planner running on "
                                       "this --lcm-url and --prefix?",
                                       bus.channel("PLAN_STATUS"), bus.timeout() + g.time_limit));
  }
  const auto& s = *answer;
  if (s.result != arm_msgs::plan_status_t::RESULT_SUCCESS) {
    fmt::print("{}: request {} ({}) failed (result {}): {}\n", bus.channel("PLAN_STATUS"),
               m.request_id, s.method, s.result, s.reason);
    return kRefused;
  }
  fmt::print(
      "{}: request {} ({}) done in {:.3g} s{}{}\n", bus.channel("PLAN_STATUS"), m.request_id,
      s.method, s.time_spent,
      !s.executed ? std::string("; not executed (--plan-only)")
      : s.trajectory_id != 0
          ? fmt::format("; trajectory {} v{} published", s.trajectory_id, s.trajectory_version)
          : fmt::format("; objective {} v{} published", s.objective_id, s.objective_version),
      s.reason.empty() ? "" : "; " + s.reason);
  return kDone;
}

int cmd_objective(Bus& bus, const std::string& file, const std::string& robot) {
  bus.need_state();
  const std::string name = robot.empty() ? bus.prefix() : robot;
  arm::model::RobotDescription description;
  try {
    description = arm::model::load_robot(name, arm::model::robot_search_path(""));
  } catch (const std::exception& e) {
    throw Failure(kUsage, fmt::format("objective: {} (pass --robot when the prefix is not a "
                                      "shipped robot's name)",
                                      e.what()));
  }
  arm::task::Objective o;
  arm::planner::ToolSpec tool;
  try {
    const auto doc = arm::model::load_yaml_file(file);
    o = arm::planner::read_objective(doc, description.model,
                                     1 + arm::messages::random_session_id() % 1000000000);
    tool = arm::planner::read_tool(doc);
  } catch (const std::exception& e) {
    throw Failure(kUsage, e.what());
  }
  arm_msgs::task_objective_t m;
  arm::planner::wire::objective_to_message(o, tool.link, tool.point, m);
  bus.publish("ARM_OBJECTIVE", m);
  if (!await_taken(
          bus, [&] { return bus.status && bus.status->active_objective_id == o.id; },
          fmt::format("objective {}", o.id))) {
    return kRefused;
  }
  fmt::print("{}: objective {} from {} in use ({} terms, {} obstacles; active law {})\n",
             bus.channel("CONTROLLER_STATUS"), o.id, file, o.terms.size(), o.obstacles.size(),
             bus.status->active_law.empty() ? "none" : bus.status->active_law);
  return kDone;
}

int cmd_sim(Bus& bus, int action, int steps) {
  bus.need_state();
  const std::int64_t start_step = bus.state->step_count;
  const bool lockstep = (bus.state->arm_flags & arm_state_t::ARM_FLAG_LOCKSTEP) != 0;
  sim_control_t m = arm::requests::make_sim_control(action, steps);
  const std::size_t refusals_before = bus.refusals.size();
  bus.publish("SIM_CONTROL", m);
  // Seen in the plant's states, or refused on REFUSAL. A lockstep plant that pauses publishes no
  // new state: its pause shows as steps that stop.
  double last_change = arm::messages::steady_seconds();
  std::int64_t last_step = start_step;
  auto refused = [&]() -> const refusal_t* {
    for (std::size_t i = refusals_before; i < bus.refusals.size(); ++i) {
      if (bus.refusals[i].offending_sender_id == bus.session()) return &bus.refusals[i];
    }
    return nullptr;
  };
  const bool ok = bus.wait(
      [&] {
        if (refused() != nullptr) return true;
        const arm_state_t& s = *bus.state;
        if (s.step_count != last_step) {
          last_step = s.step_count;
          last_change = arm::messages::steady_seconds();
        }
        const bool paused = (s.arm_flags & arm_state_t::ARM_FLAG_PAUSED) != 0;
        switch (action) {
          case sim_control_t::ACTION_PAUSE:
            return paused || (lockstep && arm::messages::steady_seconds() - last_change > 0.3);
          case sim_control_t::ACTION_RESUME:
            return !paused && s.step_count > start_step;
          case sim_control_t::ACTION_STEP:
            return s.step_count >= start_step + steps;
          case sim_control_t::ACTION_RESET:
            return (s.arm_flags & arm_state_t::ARM_FLAG_RESET) != 0;
          default:
            return true;
        }
      },
      bus.timeout());
  if (const refusal_t* r = refused()) {
    fmt::print("{}: refused by {}: {}{}\n", bus.channel("REFUSAL"), r->node_name,
               r->field.empty() ? "" : r->field + ": ", r->reason);
    return kRefused;
  }
  if (!ok) {
    throw Failure(kSilent,
                  fmt::format("the plant did not show the effect on {} within {} s "
                              "(--timeout); the request went out on {}",
                              bus.channel("ARM_STATE"), bus.timeout(), bus.channel("SIM_CONTROL")));
  }
  fmt::print("{}: done; plant at t = {:.3f} s sim (step {}), flags {}\n",
             bus.channel("SIM_CONTROL"), static_cast<double>(bus.state->sim_utime) * 1e-6,
             bus.state->step_count, arm_flags(bus.state->arm_flags));
  return kDone;
}

// ACTION_SET_PAYLOAD; done when the plant announces the payload under this request's id.
int cmd_payload(Bus& bus, double mass, const std::vector<double>& com) {
  bus.need_state();
  sim_control_t m = arm::requests::make_payload(mass, {com[0], com[1], com[2]});
  const std::size_t refusals_before = bus.refusals.size();
  bus.publish("SIM_CONTROL", m);
  const arm_msgs::plant_payload_t* answer = nullptr;
  const refusal_t* refusal = nullptr;
  bus.wait(
      [&] {
        for (std::size_t i = refusals_before; i < bus.refusals.size(); ++i) {
          if (bus.refusals[i].offending_sender_id == bus.session()) refusal = &bus.refusals[i];
        }
        for (const auto& p : bus.payloads) {
          if (p.request_id == m.request_id && p.request_sender_id == bus.session()) answer = &p;
        }
        return refusal != nullptr || answer != nullptr;
      },
      bus.timeout());
  if (refusal != nullptr) {
    fmt::print("{}: refused by {}: {}{}\n", bus.channel("REFUSAL"), refusal->node_name,
               refusal->field.empty() ? "" : refusal->field + ": ", refusal->reason);
    return kRefused;
  }
  if (answer == nullptr) {
    throw Failure(kSilent, fmt::format("the plant did not announce the payload on {} within {} s "
                                       "(--timeout); the request went out on {}",
                                       bus.channel("PLANT_PAYLOAD"), bus.timeout(),
                                       bus.channel("SIM_CONTROL")));
  }
  fmt::print("{}: payload {} kg at ({}, {}, {}) m on '{}' since t = {:.3f} s sim\n",
             bus.channel("PLANT_PAYLOAD"), answer->mass, answer->com[0], answer->com[1],
             answer->com[2], answer->body, static_cast<double>(answer->sim_utime) * 1e-6);
  return kDone;
}

}  // namespace arm::armctl
