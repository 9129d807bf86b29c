#include "session_info.hpp"

#include <utility>

namespace arm::viewer {

using nlohmann::json;

json laws_json(const controller::Registry& registry) {
  json laws = json::array();
  for (const auto& name : registry.names()) {
    const auto law = registry.create(name);
    json params = json::array();
    for (const auto& p : law->parameter_specs()) {
      const char* shape = p.shape == controller::ParameterShape::kScalar     ? "scalar"
                          : p.shape == controller::ParameterShape::kPerJoint ? "per joint"
                                                                             : "matrix";
      params.push_back({{"name", p.name},
                        {"unit", p.unit},
                        {"shape", shape},
                        {"default", p.default_value},
                        {"lower", p.lower},
                        {"upper", p.upper},
                        {"description", p.description}});
    }
    laws.push_back({{"name", name},
                    {"equation", law->equation()},
                    {"description", law->description()},
                    {"params", std::move(params)}});
  }
  return laws;
}

json hello_json(ViewerMode mode, const std::string& prefix, json robot, json extra,
                const controller::Registry& laws) {
  extra["type"] = "hello";
  extra["mode"] = mode == ViewerMode::kLive ? "live" : "replay";
  extra["prefix"] = prefix;
  extra["robot"] = std::move(robot);
  extra["laws"] = mode == ViewerMode::kLive ? laws_json(laws) : json::array();
  return extra;
}

}  // namespace arm::viewer
