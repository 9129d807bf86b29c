#include "arm/launch/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "arm/controller/plugin_loader.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/yaml_reading.hpp"
#include "arm/planner/objective_file.hpp"
#include "arm/planner/planner_registry.hpp"
#include "arm/plant/plant.hpp"
#include "scenario_sections.hpp"

namespace arm::launch {

using detail::check_in_range;
using detail::check_law;
using detail::check_name;
using detail::check_time;
using detail::fail;
using detail::join;
using detail::joint_vector;
using detail::kMaxDuration;
using detail::non_negative;
using detail::payload_mass;
using detail::payload_point;
using detail::positive;
using detail::read_certificate;
using detail::read_gains;
using detail::read_guard;
using detail::read_supervisor;
using detail::read_window;
using detail::YamlAt;

namespace {

// controller.plugins: [libmylaw.so, /abs/libother.so]: loaded now, relative paths from the
// scenario's folder, so that the law names and gains after them are checked with their laws.
void read_plugins(const YamlAt& at, Scenario& s) {
  if (!at.node.IsSequence() || at.node.size() == 0) {
    fail(at, "must be a list of control-law plugin files (shared libraries)");
  }
  const std::filesystem::path folder = std::filesystem::path(s.file).parent_path();
  std::vector<std::string> paths;
  paths.reserve(at.node.size());
  for (std::size_t i = 0; i < at.node.size(); ++i) {
    const std::filesystem::path p(at.at(i).text());
    paths.push_back(p.is_relative() ? (folder / p).string() : p.string());
  }
  try {
    s.registry = controller::registry_with_plugins(paths);
  } catch (const controller::PluginError& e) {
    fail(at, e.what());
  }
  s.controller.plugins = paths;
}

}  // namespace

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

const controller::Registry& Scenario::laws() const {
  return registry ? *registry : controller::default_registry();
}

const std::string& Scenario::channel_prefix() const {
  return prefix.empty() ? robot_description.model.name : prefix;
}

std::shared_ptr<const planner::Objective> Scenario::final_objective() const {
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

std::string parse_gain(const std::string& text, controller::ParameterValues& values) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    return fmt::format("gain '{}' is not name=value (e.g. kp=20 or kd[1]=0.5)", text);
  }
  const std::string name = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end == value.c_str() || *end != '\0') {
    return fmt::format("gain '{}': '{}' is not a number", text, value);
  }
  if (!std::isfinite(v)) {  // strtod takes "nan" and "inf", and overflows to inf
    return fmt::format("gain '{}': '{}' is not a finite number", text, value);
  }
  values[name].push_back(v);
  return "";
}

Scenario load_scenario(const std::string& file, const std::string& robots_dir,
                       const std::string& robot_override) {
  try {
    const YamlAt doc = model::detail::load_yaml_file(file);
    if (!doc.node.IsMap()) {
      throw ScenarioError(
          fmt::format("{}: the file must be a YAML mapping (robot:, clock:, ...)", file));
    }
    for (const char* k : {"obstacles", "goal"}) {
      if (doc.has(k)) {
        fail(doc.child(k),
             "goals and obstacles belong to an objective: put them in an event's 'objective:' "
             "(the controller's) or 'task:' (the planner's)");
      }
    }
    doc.only_keys({"name", "description", "cites", "robot", "prefix", "clock", "duration",
                   "initial_q", "plant", "controller", "planner", "events", "expect"});
    Scenario s;
    s.file = file;
    s.name =
        doc.has("name") ? doc.child("name").text() : std::filesystem::path(file).stem().string();
    if (doc.has("name")) check_name(doc.child("name"), s.name);
    if (doc.has("description")) s.description = doc.child("description").text();
    if (doc.has("cites")) s.cites = doc.child("cites").text();

    // robot
    if (robot_override.empty()) {
      const YamlAt robot = doc.child("robot");
      s.robot = robot.text();
      std::string robot_ref = s.robot;
      const std::filesystem::path as_path(s.robot);
      if ((as_path.extension() == ".yaml" || as_path.extension() == ".yml" ||
           as_path.extension() == ".urdf") &&
          as_path.is_relative()) {
        robot_ref = (std::filesystem::path(file).parent_path() / as_path).string();
      }
      try {
        s.robot_description = model::load_robot(robot_ref, model::robot_search_path(robots_dir));
      } catch (const model::ModelError& e) {
        fail(robot, e.what());
      }
    } else {
      if (doc.has("robot")) (void)doc.child("robot").text();  // still a string
      s.robot = robot_override;
      s.robot_description = model::load_robot(robot_override, model::robot_search_path(robots_dir));
    }
    const int dof = s.dof();
    const std::string& robot_name = s.robot_description.model.name;

    if (doc.has("prefix")) s.prefix = doc.child("prefix").text();
    if (doc.has("clock")) {
      const YamlAt c = doc.child("clock");
      const std::string clock = c.text();
      if (clock == "lockstep") {
        s.clock = Clock::kLockstep;
      } else if (clock == "realtime") {
        s.clock = Clock::kRealtime;
      } else {
        fail(c, fmt::format("must be lockstep or realtime, got '{}'", clock));
      }
    }
    if (doc.has("duration")) {
      const YamlAt duration = doc.child("duration");
      s.duration = positive(duration);
      if (s.duration > kMaxDuration) {
        fail(duration, fmt::format("must be at most {} s, got {}", kMaxDuration, s.duration));
      }
    }
    if (doc.has("initial_q")) {
      const YamlAt q = doc.child("initial_q");
      s.initial_q = joint_vector(q, dof, robot_name);
      check_in_range(q, s.initial_q, s.robot_description.model);
    }

    if (doc.has("plant")) {
      s.has_plant_section = true;
      try {
        s.plant = plant::load_plant_options(file, "plant");  // its errors name file and key
      } catch (const ScenarioError&) {
        throw;
      } catch (const std::exception& e) {  // ModelError or PlantError, by plant library version
        throw ScenarioError(e.what());
      }
    }
    // A bare URDF's joints are ideal torque sources (no motor data): the motor layer is off
    // unless the file asks for it (then the plant refuses, naming the joint).
    if (s.robot_description.actuators_assumed &&
        !(doc.has("plant") && doc.child("plant").has("motors"))) {
      s.plant.motors = false;
    }

    if (doc.has("controller")) {
      const YamlAt c = doc.child("controller");
      c.only_keys({"plugins", "law", "gains", "state_timeout", "max_torque_jump", "status_period",
                   "set_point", "stall", "rest", "model_error", "lyapunov_floor", "guard"});
      if (c.has("plugins")) read_plugins(c.child("plugins"), s);
      if (c.has("law")) s.controller.law = c.child("law").text();
      if (c.has("gains") && s.controller.law.empty()) {
        fail(c.child("gains"), "gains need a law (controller.law)");
      }
      if (!s.controller.law.empty()) {
        const YamlAt law = c.child("law");
        if (!s.laws().contains(s.controller.law)) {
          fail(law, fmt::format("unknown law '{}'; known laws: {}", s.controller.law,
                                join(s.laws().names())));
        }
        const YamlAt gains = c.has("gains") ? c.child("gains") : law;
        if (c.has("gains")) s.controller.gains = read_gains(s.laws(), gains, s.controller.law, dof);
        check_law(s.laws(), law, gains, s.controller.law, s.controller.gains, s.robot_description,
                  s.plant.dt);
      }
      if (c.has("state_timeout")) s.controller.state_timeout = positive(c.child("state_timeout"));
      if (c.has("max_torque_jump"))
        s.controller.max_torque_jump = positive(c.child("max_torque_jump"));
      if (c.has("status_period")) s.controller.status_period = positive(c.child("status_period"));
      if (c.has("lyapunov_floor"))
        s.controller.lyapunov_floor = non_negative(c.child("lyapunov_floor"));
      if (c.has("set_point"))
        s.controller.set_point = joint_vector(c.child("set_point"), dof, robot_name);
      if (c.has("stall")) {
        const YamlAt st = c.child("stall");
        st.only_keys({"velocity", "gradient", "task_gradient", "sigma", "goal_tolerance", "dwell"});
        controller::StallOptions o;
        o.velocity_threshold =
            st.has("velocity") ? positive(st.child("velocity")) : o.velocity_threshold;
        o.gradient_threshold =
            st.has("gradient") ? positive(st.child("gradient")) : o.gradient_threshold;
        o.task_gradient_threshold = st.has("task_gradient") ? positive(st.child("task_gradient"))
                                                            : o.task_gradient_threshold;
        o.sigma_threshold = st.has("sigma") ? positive(st.child("sigma")) : o.sigma_threshold;
        o.goal_tolerance =
            st.has("goal_tolerance") ? positive(st.child("goal_tolerance")) : o.goal_tolerance;
        o.dwell_time = st.has("dwell") ? positive(st.child("dwell")) : o.dwell_time;
        s.controller.stall = o;
      }
      if (c.has("rest")) {
        const YamlAt r = c.child("rest");
        r.only_keys({"speed", "dwell", "tolerance"});
        controller::RestDetectorOptions o;  // certificate.hpp: what each means, and the defaults
        if (r.has("speed")) o.speed = positive(r.child("speed"));              // [rad/s]
        if (r.has("dwell")) o.dwell = positive(r.child("dwell"));              // [s]
        if (r.has("tolerance")) o.tolerance = positive(r.child("tolerance"));  // [rad]
        s.controller.rest = o;
      }
      if (c.has("model_error")) {
        const YamlAt me = c.child("model_error");
        me.only_keys({"payload_mass", "payload_com", "scale"});
        ModelErrorSection e;
        if (me.has("payload_mass"))
          e.payload_mass = payload_mass(me.child("payload_mass"), s.robot_description.model);
        if (me.has("payload_com")) e.payload_com = payload_point(me.child("payload_com"));
        if (me.has("scale")) {
          e.scale = positive(me.child("scale"));
          if (!std::isfinite(e.scale) || e.scale > 100.0)
            fail(me.child("scale"), fmt::format("must be in (0, 100], got {}", e.scale));
        }
        s.controller.model_error = e;
      }
      if (c.has("guard")) s.controller.guard = read_guard(c.child("guard"), s);
    }

    if (doc.has("planner")) {
      const YamlAt pl = doc.child("planner");
      pl.only_keys({"law", "gains", "tracking_law", "tracking_gains", "acceleration_limit",
                    "resend_period", "knot_interval", "supervisor"});
      if (pl.has("law")) s.planner.law = pl.child("law").text();
      const YamlAt law = pl.has("law") ? pl.child("law") : pl;
      if (pl.has("gains"))
        s.planner.gains = read_gains(s.laws(), pl.child("gains"), s.planner.law, dof);
      check_law(s.laws(), law, pl.has("gains") ? pl.child("gains") : law, s.planner.law,
                s.planner.gains, s.robot_description, s.plant.dt);
      if (pl.has("tracking_law")) s.planner.tracking_law = pl.child("tracking_law").text();
      const YamlAt tlaw = pl.has("tracking_law") ? pl.child("tracking_law") : pl;
      if (pl.has("tracking_gains"))
        s.planner.tracking_gains =
            read_gains(s.laws(), pl.child("tracking_gains"), s.planner.tracking_law, dof);
      check_law(s.laws(), tlaw, pl.has("tracking_gains") ? pl.child("tracking_gains") : tlaw,
                s.planner.tracking_law, s.planner.tracking_gains, s.robot_description, s.plant.dt);
      if (pl.has("acceleration_limit"))
        s.planner.acceleration_limit = positive(pl.child("acceleration_limit"));
      if (pl.has("resend_period"))
        s.planner.resend_period = non_negative(pl.child("resend_period"));
      if (pl.has("knot_interval"))
        s.planner.knot_interval = non_negative(pl.child("knot_interval"));
      if (pl.has("supervisor")) s.planner.supervisor = read_supervisor(pl.child("supervisor"));
    }

    if (doc.has("events")) {
      const YamlAt events = doc.child("events");
      const std::size_t n = events.sequence_size();
      for (std::size_t i = 0; i < n; ++i) {
        const YamlAt e = events.at(i);
        e.only_keys({"at", "select", "set_point", "objective", "task", "payload"});
        ScenarioEvent ev;
        ev.key = e.key;
        const YamlAt at = e.child("at");
        ev.at = non_negative(at);
        check_time(at, ev.at, s.duration);
        if (int{e.has("select")} + int{e.has("set_point")} + int{e.has("objective")} +
                int{e.has("task")} + int{e.has("payload")} !=
            1) {
          fail(e,
               "an event has exactly one of 'select', 'set_point', 'objective', 'task' and "
               "'payload'");
        }
        if (e.has("payload")) {
          const YamlAt pl = e.child("payload");
          pl.only_keys({"mass", "com"});
          ev.kind = ScenarioEvent::Kind::kPayload;
          ev.payload_mass = payload_mass(pl.child("mass"), s.robot_description.model);
          ev.payload_com =
              pl.has("com") ? payload_point(pl.child("com")) : std::vector<double>{0.0, 0.0, 0.0};
        } else if (e.has("select")) {
          const YamlAt sel = e.child("select");
          sel.only_keys({"law", "gains"});
          ev.kind = ScenarioEvent::Kind::kSelect;
          const YamlAt law = sel.child("law");
          ev.law = law.text();
          if (!s.laws().contains(ev.law)) {
            fail(law,
                 fmt::format("unknown law '{}'; known laws: {}", ev.law, join(s.laws().names())));
          }
          const YamlAt gains = sel.has("gains") ? sel.child("gains") : law;
          if (sel.has("gains")) ev.gains = read_gains(s.laws(), gains, ev.law, dof);
          check_law(s.laws(), law, gains, ev.law, ev.gains, s.robot_description, s.plant.dt);
        } else if (e.has("objective") || e.has("task")) {
          const bool task = e.has("task");
          ev.kind = task ? ScenarioEvent::Kind::kTask : ScenarioEvent::Kind::kObjective;
          // ids 1, 2, ... by position in the file: unique within the controller's session (a
          // task's objective goes out under the planner's own id, versions counting up)
          ev.objective = std::make_shared<const planner::Objective>(
              planner::read_objective(e.child(task ? "task" : "objective"),
                                      s.robot_description.model, static_cast<std::int64_t>(i) + 1));
        } else {
          ev.kind = ScenarioEvent::Kind::kSetPoint;
          ev.set_point = joint_vector(e.child("set_point"), dof, robot_name);
        }
        s.events.push_back(std::move(ev));
      }
      std::stable_sort(s.events.begin(), s.events.end(),
                       [](const ScenarioEvent& a, const ScenarioEvent& b) { return a.at < b.at; });
    }
    // The plant's world: every distinct obstacle of the objective and task events, there from
    // the start (the plant's obstacles are static; plant/README.md, "Contact").
    for (const ScenarioEvent& ev : s.events) {
      if (!ev.objective) continue;
      for (const planner::Obstacle& o : ev.objective->obstacles) {
        plant::ContactObstacle c;
        c.id = o.id;
        c.name = o.name;
        c.shape.kind = o.shape == planner::Obstacle::Shape::kBox ? model::Shape::Kind::kBox
                       : o.shape == planner::Obstacle::Shape::kCylinder
                           ? model::Shape::Kind::kCylinder
                           : model::Shape::Kind::kSphere;
        c.shape.size = o.dims;
        c.shape.origin = o.pose;
        const bool seen = std::any_of(
            s.plant.contact.obstacles.begin(), s.plant.contact.obstacles.end(),
            [&](const plant::ContactObstacle& x) {
              return x.id == c.id && x.shape.kind == c.shape.kind && x.shape.size == c.shape.size &&
                     x.shape.origin.matrix() == c.shape.origin.matrix();
            });
        if (!seen) s.plant.contact.obstacles.push_back(std::move(c));
      }
    }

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
        if (!s.final_objective() || s.final_objective()->goal_kind == planner::GoalKind::kNone)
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
        if (!s.planner.supervisor)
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
