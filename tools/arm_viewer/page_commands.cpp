#include "page_commands.hpp"

#include <fmt/format.h>

#include <cmath>
#include <utility>
#include <vector>

#include "requests.hpp"

namespace arm::viewer {

using nlohmann::json;

namespace {

constexpr std::size_t kMaxCommandBytes = 65536;

double number(const json& c, const char* key, const char* what) {
  if (!c.contains(key)) throw PageError(fmt::format("{}: '{}' is missing", what, key));
  const json& v = c.at(key);
  if (!v.is_number()) throw PageError(fmt::format("{}: '{}' must be a number", what, key));
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw PageError(fmt::format("{}: '{}' is not finite", what, key));
  return x;
}

std::vector<double> numbers(const json& v, const std::string& what) {
  if (!v.is_array()) throw PageError(fmt::format("{} must be an array of numbers", what));
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number()) throw PageError(fmt::format("{}[{}] must be a number", what, i));
    const double x = v[i].get<double>();
    if (!std::isfinite(x)) throw PageError(fmt::format("{}[{}] is not finite", what, i));
    out.push_back(x);
  }
  return out;
}

std::string text(const json& c, const char* key, const char* what, const std::string& fallback) {
  if (!c.contains(key)) return fallback;
  if (!c.at(key).is_string()) throw PageError(fmt::format("{}: '{}' must be a string", what, key));
  return c.at(key).get<std::string>();
}

int whole(const json& c, const char* key, const char* what, int fallback, int lo, int hi) {
  if (!c.contains(key)) return fallback;
  const double x = number(c, key, what);
  if (x != std::floor(x) || x < lo || x > hi)
    throw PageError(fmt::format("{}: '{}' must be a whole number in {}..{}", what, key, lo, hi));
  return static_cast<int>(x);
}

BusRequest selection(const json& c) {
  using S = arm_msgs::controller_select_t;
  const std::string action = text(c, "action", "select", "select");
  const int code = action == "select"       ? int{S::ACTION_SELECT}
                   : action == "validate"   ? int{S::ACTION_VALIDATE_ONLY}
                   : action == "update"     ? int{S::ACTION_UPDATE_PARAMS}
                   : action == "deactivate" ? int{S::ACTION_DEACTIVATE}
                                            : 0;
  if (code == 0)
    throw PageError(
        fmt::format("select: action '{}' is not select, validate, update or deactivate", action));
  const std::string law = text(c, "law", "select", "");
  if (law.empty() && code != S::ACTION_DEACTIVATE) throw PageError("select: 'law' is missing");
  std::vector<std::string> gains;
  if (c.contains("gains")) {
    const json& g = c.at("gains");
    if (!g.is_object())
      throw PageError("select: 'gains' must be an object {name: number or [numbers]}");
    for (const auto& [name, value] : g.items()) {
      // A list is the law's shape: per joint, a matrix's diagonal or its rows (row major);
      // the controller checks the count. It goes out as the name repeated, in order.
      const json list = value.is_array() ? value : json::array({value});
      if (list.empty()) throw PageError(fmt::format("select: gain '{}' has no values", name));
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string which = value.is_array() ? fmt::format("gain '{}'[{}]", name, i)
                                                   : fmt::format("gain '{}'", name);
        if (!list[i].is_number())
          throw PageError(fmt::format("select: {} must be a number", which));
        const double x = list[i].get<double>();
        if (!std::isfinite(x)) throw PageError(fmt::format("select: {} is not finite", which));
        gains.push_back(fmt::format("{}={:.17g}", name, x));
      }
    }
  }
  auto m = requests::make_selection(code, code == S::ACTION_DEACTIVATE ? "" : law, gains, 0);
  const std::int64_t id = m.request_id;
  return {"CONTROLLER_SELECT", std::move(m), id};
}

arm_msgs::obstacle_t obstacle(const json& o, int id) {
  if (!o.is_object()) throw PageError(fmt::format("obstacles[{}] must be an object", id - 1));
  const std::string shape = text(o, "shape", "obstacle", "");
  if (!o.contains("position")) throw PageError("obstacle: 'position' is missing");
  if (!o.contains("dims")) throw PageError("obstacle: 'dims' is missing");
  std::vector<double> v = numbers(o.at("position"), "obstacle position");
  if (v.size() != 3) throw PageError("obstacle: 'position' must be [x, y, z]");
  const std::vector<double> dims = numbers(o.at("dims"), "obstacle dims");
  v.insert(v.end(), dims.begin(), dims.end());
  const std::string name = text(o, "name", "obstacle", fmt::format("{} {}", shape, id));
  return requests::make_obstacle(shape, v, id, name);
}

BusRequest goal(const json& c) {
  requests::GoalRequest g;
  if (c.contains("position")) g.position = numbers(c.at("position"), "goal position");
  if (c.contains("q")) g.q = numbers(c.at("q"), "goal q");
  g.method = text(c, "method", "goal", g.method);
  if (c.contains("time_limit")) g.time_limit = number(c, "time_limit", "goal");
  if (c.contains("obstacles")) {
    const json& list = c.at("obstacles");
    if (!list.is_array()) throw PageError("goal: 'obstacles' must be an array");
    if (list.size() > 64) throw PageError("goal: at most 64 obstacles");
    for (std::size_t i = 0; i < list.size(); ++i)
      g.obstacles.push_back(obstacle(list[i], static_cast<int>(i) + 1));
  }
  auto m = requests::make_goal_request(g);
  const std::int64_t id = m.request_id;
  return {"PLANNER_REQUEST", std::move(m), id};
}

BusRequest sim(int action, int steps) {
  auto m = requests::make_sim_control(action, steps);
  const std::int64_t id = m.request_id;
  return {"SIM_CONTROL", std::move(m), id};
}

std::variant<BusRequest, ReplayRequest> live(const std::string& cmd, const json& c,
                                             const arm_msgs::arm_state_t* state) {
  using S = arm_msgs::sim_control_t;
  if (cmd == "select") return selection(c);
  if (cmd == "goal") return goal(c);
  if (cmd == "set_point") {
    if (state == nullptr) throw PageError("set_point: no state has been heard yet");
    if (!c.contains("q")) throw PageError("set_point: 'q' is missing");
    auto m = requests::make_set_point(numbers(c.at("q"), "set_point q"), *state);
    const std::int64_t id = m.trajectory_id;
    return BusRequest{"ARM_REFERENCE", std::move(m), id};
  }
  if (cmd == "pause") return sim(S::ACTION_PAUSE, 0);
  if (cmd == "resume") return sim(S::ACTION_RESUME, 0);
  if (cmd == "reset") return sim(S::ACTION_RESET, 0);
  if (cmd == "step") return sim(S::ACTION_STEP, whole(c, "n", "step", 1, 1, 1000000));
  throw PageError(fmt::format(
      "unknown command '{}' (live: select, set_point, goal, pause, resume, step, reset)", cmd));
}

ReplayRequest replay(const std::string& cmd, const json& c) {
  using K = ReplayRequest::Kind;
  if (cmd == "seek") return {K::kSeek, number(c, "t", "seek")};
  if (cmd == "play") return {K::kPlay, 0.0};
  if (cmd == "pause") return {K::kPause, 0.0};
  if (cmd == "speed") {
    const double v = number(c, "value", "speed");
    if (!(v >= 0.01 && v <= 100.0)) throw PageError("speed: 'value' must be in 0.01..100");
    return {K::kSpeed, v};
  }
  if (cmd == "step") return {K::kStep, static_cast<double>(whole(c, "n", "step", 1, 1, 10000))};
  throw PageError(
      fmt::format("unknown command '{}' (replay: seek, play, pause, speed, step)", cmd));
}

}  // namespace

PageCommand parse_page_command(const std::string& text_in, ViewerMode mode,
                               const arm_msgs::arm_state_t* newest_state) {
  json c;
  try {
    c = json::parse(text_in);
  } catch (const json::exception& e) {
    throw PageError(fmt::format("malformed JSON: {}", e.what()));
  }
  if (!c.is_object()) throw PageError("a command must be a JSON object {\"cmd\": ...}");
  PageCommand out;
  if (c.contains("id")) out.id = c.at("id");
  if (!c.contains("cmd") || !c.at("cmd").is_string())
    throw PageError("a command needs \"cmd\": a string");
  out.cmd = c.at("cmd").get<std::string>();
  try {
    if (mode == ViewerMode::kLive) {
      out.action = live(out.cmd, c, newest_state);
    } else {
      out.action = replay(out.cmd, c);
    }
  } catch (const requests::RequestError& e) {
    throw PageError(e.what());
  } catch (const json::exception& e) {
    throw PageError(fmt::format("{}: {}", out.cmd, e.what()));
  }
  return out;
}

json ok_reply(const PageCommand& c, json extra) {
  extra["type"] = "reply";
  extra["id"] = c.id;
  extra["cmd"] = c.cmd;
  extra["ok"] = true;
  return extra;
}

PageInput::Result PageInput::read(const std::string& text_in,
                                  const arm_msgs::arm_state_t* newest_state) {
  try {
    if (text_in.size() > kMaxCommandBytes)
      throw PageError(
          fmt::format("a command of {} bytes; at most {}", text_in.size(), kMaxCommandBytes));
    return {parse_page_command(text_in, mode_, newest_state), nullptr};
  } catch (const PageError& e) {
    const long n = ++bad_inputs_;
    json id = nullptr, cmd = nullptr;
    // Echo id and cmd when the text was an object that had them, so the page can match.
    const json parsed =
        text_in.size() > kMaxCommandBytes ? json() : json::parse(text_in, nullptr, false);
    if (parsed.is_object()) {
      if (parsed.contains("id")) id = parsed.at("id");
      if (parsed.contains("cmd") && parsed.at("cmd").is_string()) cmd = parsed.at("cmd");
    }
    return {std::nullopt,
            {{"type", "reply"},
             {"ok", false},
             {"id", id},
             {"cmd", cmd},
             {"error", e.what()},
             {"bad_inputs", n}}};
  }
}

}  // namespace arm::viewer
