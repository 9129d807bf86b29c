// The first message a page gets: what it is looking at (live or replay, which arm, its
// geometry) and what it can ask for (the laws of the controller's registry with their gains).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "page_commands.hpp"

namespace arm::viewer {

/// [{name, equation, description, params: [{name, unit, shape, default, lower, upper}]}].
nlohmann::json laws_json();

/// {"type": "hello", mode: "live"|"replay", prefix, robot, laws, ...extra}.
nlohmann::json hello_json(ViewerMode mode, const std::string& prefix, nlohmann::json robot,
                          nlohmann::json extra = nlohmann::json::object());

}  // namespace arm::viewer
