#include "arm/launch/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "arm/config/scenario_file.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/yaml_reading.hpp"
#include "arm/planner/objective_file.hpp"
#include "plant_scenario.hpp"
#include "scenario_sections.hpp"

namespace arm::launch {

using detail::check_name;
using detail::check_time;
using detail::fail;
using detail::join;
using detail::joint_vector;
using detail::non_negative;
using detail::positive;
using detail::read_certificate;
using detail::read_window;
using detail::YamlAt;

int Expectations::count() const {
  return (final_error_below ? 1 : 0) + (final_speed_below ? 1 : 0) + (peak_torque_below ? 1 : 0) +
         (peak_torque_above ? 1 : 0) + (final_error_above ? 1 : 0) + (max_refusals ? 1 : 0) +
         (recoverable_watchdog_trips ? 1 : 0) + (swaps ? 1 : 0) +
         (lyapunov_non_increasing ? 1 : 0) + (certified ? 1 : 0) +
         (final_goal_error_below ? 1 : 0) + (stalls ? 1 : 0) + (supervisor ? 1 : 0) +
         (parameter_error_falls ? 1 : 0) +
         (certificate ? (certificate->every ? 1 : 0) + static_cast<int>(certificate->laws.size())
                      : 0) +
         1;
}

const controller::Registry& Scenario::laws() const { return controller::registry_of(controller); }

const std::string& Scenario::channel_prefix() const {
  return prefix.empty() ? robot_description.model.name : prefix;
}

namespace {

// The objective and task events, for the plant's world (plant::obstacle_schedule).
std::vector<plant::TimedObjective> timed_objectives(const Scenario& s) {
  std::vector<plant::TimedObjective> out;
  for (const ScenarioEvent& e : s.events) {
    if (e.objective) out.push_back({e.at, e.objective.get(), fmt::format("{}: {}", s.file, e.key)});
  }
  return out;
}

}  // namespace

std::vector<plant::ObstacleEvent> plant_obstacle_events(const Scenario& s) {
  return plant::obstacle_schedule(timed_objectives(s)).later;
}

std::shared_ptr<const task::Objective> Scenario::final_objective() const {
  for (std::size_t i = events.size(); i-- > 0;) {
    if (events[i].kind == ScenarioEvent::Kind::kObjective ||
        events[i].kind == ScenarioEvent::Kind::kTask)
      return events[i].objective;
  }
  return nullptr;
}

std::vector<double> Scenario::final_set_point() const {
  for (std::size_t i = events.size(); i-- > 0;) {  // the last set point wins
    if (events[i].kind == ScenarioEvent::Kind::kSetPoint) return events[i].set_point;
  }
  if (!controller.set_point.empty()) return controller.set_point;
  return initial_q;
}

Scenario load_scenario(const std::string& file, const std::string& robots_dir,
                       const std::string& robot_override) {
  try {
    // The common part (robot, prefix, clock, duration, the events' times and kinds), as every
    // node's --scenario reads it.
    const config::ScenarioFile common =
        config::open_scenario_file(file, robots_dir, robot_override);
    const YamlAt& doc = common.doc;
    Scenario s;
    s.file = file;
    s.name =
        doc.has("name") ? doc.child("name").text() : std::filesystem::path(file).stem().string();
    if (doc.has("name")) check_name(doc.child("name"), s.name);
    if (doc.has("description")) s.description = doc.child("description").text();
    if (doc.has("cites")) s.cites = doc.child("cites").text();
    s.robot = common.robot;
    s.robot_description = common.robot_description;
    s.prefix = common.prefix;
    s.clock = common.clock;
    s.duration = common.duration;
    const int dof = s.dof();
    const std::string& robot_name = s.robot_description.model.name;

    // The plant's keys, with the plant node's readers (plant/node/plant_scenario.hpp).
    if (doc.has("initial_q")) {
      s.initial_q = plant::read_initial_q(doc.child("initial_q"), s.robot_description.model);
    }
    s.has_plant_section = doc.has("plant");
    try {
      s.plant = plant::read_plant_section(common);
    } catch (const ScenarioError&) {
      throw;
    } catch (const std::exception& e) {  // ModelError or PlantError, by plant library version
      throw ScenarioError(e.what());
    }

    if (doc.has("controller")) {
      // the controller's own reader: its errors name file and key, as the other sections' do
      s.controller = controller::read_controller_config(doc.child("controller"),
                                                        s.robot_description.model, s.plant.dt);
    }

    if (doc.has("planner")) {
      s.planner = planner::read_planner_config(doc.child("planner"), s.laws(),
                                               s.robot_description.model, s.plant.dt);
    }

    for (const config::TimedEntry& t : common.events) {
      ScenarioEvent ev;
      ev.key = t.key;
      ev.at = t.at;
      if (t.kind == "payload") {
        const plant::PayloadEvent p = plant::read_payload_event(common, t);
        ev.kind = ScenarioEvent::Kind::kPayload;
        ev.payload_mass = p.mass;
        ev.payload_com = {p.com.x(), p.com.y(), p.com.z()};
      } else if (t.kind == "select") {
        ev.kind = ScenarioEvent::Kind::kSelect;
        const controller::SelectEvent sel =
            controller::read_select_event(t.value, s.laws(), s.robot_description.model, s.plant.dt);
        ev.law = sel.law;
        ev.gains = sel.gains;
      } else if (t.kind == "objective" || t.kind == "task") {
        ev.kind = t.kind == "task" ? ScenarioEvent::Kind::kTask : ScenarioEvent::Kind::kObjective;
        // ids 1, 2, ... by position in the file: unique within the controller's session (a
        // task's objective goes out under the planner's own id, versions counting up)
        ev.objective = std::make_shared<const task::Objective>(planner::read_objective(
            t.value, s.robot_description.model, static_cast<std::int64_t>(t.index) + 1));
      } else {
        ev.kind = ScenarioEvent::Kind::kSetPoint;
        ev.set_point = joint_vector(t.value, dof, robot_name);
      }
      s.events.push_back(std::move(ev));
    }
    std::stable_sort(s.events.begin(), s.events.end(),
                     [](const ScenarioEvent& a, const ScenarioEvent& b) { return a.at < b.at; });
    // The plant's world at t = 0: the obstacles of the objective in force then (the later
    // events' are plant_obstacle_events; the plant node reads the same with
    // plant::read_obstacle_schedule).
    s.plant.contact.obstacles = plant::obstacle_schedule(timed_objectives(s)).initial;

    if (doc.has("expect")) {
      const YamlAt x = doc.child("expect");
      x.only_keys({"final_error_below", "final_error_above", "final_speed_below",
                   "peak_torque_below", "peak_torque_above", "max_refusals",
                   "recoverable_watchdog_trips", "swaps", "swap_window", "lyapunov_non_increasing",
                   "certified", "final_goal_error_below", "stalls", "supervisor",
                   "parameter_error_falls", "certificate"});
      Expectations& e = s.expect;
      const bool need_set_point = x.has("final_error_below") || x.has("final_error_above");
      if (x.has("final_error_below")) e.final_error_below = positive(x.child("final_error_below"));
      if (x.has("final_error_above")) e.final_error_above = positive(x.child("final_error_above"));
      if (need_set_point && s.final_set_point().empty()) {
        fail(x.child(x.has("final_error_below") ? "final_error_below" : "final_error_above"),
             "needs a set point to measure the error against (controller.set_point, a "
             "set_point event or initial_q)");
      }
      if (x.has("final_speed_below")) e.final_speed_below = positive(x.child("final_speed_below"));
      if (x.has("peak_torque_below")) e.peak_torque_below = positive(x.child("peak_torque_below"));
      if (x.has("peak_torque_above")) e.peak_torque_above = positive(x.child("peak_torque_above"));
      if (x.has("max_refusals")) {
        const YamlAt m = x.child("max_refusals");
        const double v = non_negative(m);
        if (v != std::floor(v)) fail(m, fmt::format("must be a whole number, got {}", v));
        e.max_refusals = static_cast<long>(v);
      }
      if (x.has("recoverable_watchdog_trips")) {
        const YamlAt m = x.child("recoverable_watchdog_trips");
        const double v = non_negative(m);
        if (v != std::floor(v)) fail(m, fmt::format("must be a whole number, got {}", v));
        e.recoverable_watchdog_trips = static_cast<long>(v);
      }
      if (x.has("swap_window")) e.swap_window = non_negative(x.child("swap_window"));
      if (x.has("swaps")) {
        const YamlAt sw = x.child("swaps");
        std::vector<ExpectedSwap> swaps;
        const std::size_t n = sw.sequence_size();
        for (std::size_t i = 0; i < n; ++i) {
          const YamlAt one = sw.at(i);
          one.only_keys({"at", "law"});
          ExpectedSwap es;
          if (one.has("at")) {
            const YamlAt at = one.child("at");
            es.at = non_negative(at);
            check_time(at, es.at, s.duration);
            if (!swaps.empty() && std::isfinite(swaps.back().at) && es.at < swaps.back().at)
              fail(at, "swaps must be in time order");
          }
          const YamlAt law = one.child("law");
          es.law = law.text();
          if (!s.laws().contains(es.law)) {
            fail(law,
                 fmt::format("unknown law '{}'; known laws: {}", es.law, join(s.laws().names())));
          }
          swaps.push_back(es);
        }
        e.swaps = swaps;
      }
      if (x.has("lyapunov_non_increasing")) {
        e.lyapunov_non_increasing =
            read_window(x.child("lyapunov_non_increasing"), s.duration, true);
      }
      if (x.has("certified")) e.certified = read_window(x.child("certified"), s.duration, false);
      if (x.has("final_goal_error_below")) {
        const YamlAt g = x.child("final_goal_error_below");
        e.final_goal_error_below = positive(g);
        if (!s.final_objective() || s.final_objective()->goal_kind == task::GoalKind::kNone)
          fail(g, "needs an objective event with a goal to measure the error against");
      }
      if (x.has("stalls")) {
        const YamlAt st = x.child("stalls");
        std::vector<std::string> reasons;
        for (std::size_t i = 0; i < st.sequence_size(); ++i) {
          const std::string r = st.at(i).text();
          if (r != "local_minimum" && r != "singularity" && r != "no_progress")
            fail(st.at(i), fmt::format("'{}' is not local_minimum, singularity or no_progress", r));
          reasons.push_back(r);
        }
        e.stalls = reasons;
      }
      if (x.has("parameter_error_falls")) {
        const YamlAt pf = x.child("parameter_error_falls");
        pf.only_keys({"after", "factor"});
        ParameterErrorFall f;
        const YamlAt after = pf.child("after");
        f.after = non_negative(after);
        check_time(after, f.after, s.duration);
        if (pf.has("factor")) {
          f.factor = positive(pf.child("factor"));
          if (!(f.factor < 1.0))
            fail(pf.child("factor"), fmt::format("must be < 1, got {}", f.factor));
        }
        e.parameter_error_falls = f;
      }
      if (x.has("supervisor")) {
        const YamlAt sv = x.child("supervisor");
        std::vector<std::string> names;
        for (std::size_t i = 0; i < sv.sequence_size(); ++i) {
          const std::string r = sv.at(i).text();
          if (r != "task" && r != "stall_planned" && r != "plan_failed" && r != "near_goal" &&
              r != "stall_ignored")
            fail(sv.at(i), fmt::format("'{}' is not task, stall_planned, plan_failed, near_goal "
                                       "or stall_ignored",
                                       r));
          names.push_back(r);
        }
        if (!s.planner.supervisor.enabled)
          fail(sv, "needs a planner.supervisor section (the supervisor is off without one)");
        e.supervisor = names;
      }
      if (x.has("certificate"))
        e.certificate = read_certificate(x.child("certificate"), s.duration, s.laws());
    }
    return s;
  } catch (const model::ModelError& e) {
    throw ScenarioError(e.what());
  }
}

}  // namespace arm::launch
