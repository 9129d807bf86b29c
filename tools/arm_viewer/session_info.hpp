// The first message a page gets: what it is looking at (live or replay, which arm, its
// geometry) and what it can ask for (the laws of the controller's registry with their gains:
// the built-in ones and those of the plugins arm-viewer --plugin loads).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "arm/controller/registry.hpp"
#include "page_commands.hpp"

namespace arm::viewer {

/// [{name, equation, description, params: [{name, unit, shape, default, lower, upper}]}], one
/// per law of `registry`, sorted by name.
nlohmann::json laws_json(const controller::Registry& registry = controller::default_registry());

/// {"type": "hello", mode: "live"|"replay", prefix, robot, laws, ...extra}; laws: those of `laws`
/// when live (the page offers them to swap to), none in a replay.
nlohmann::json hello_json(ViewerMode mode, const std::string& prefix, nlohmann::json robot,
                          nlohmann::json extra = nlohmann::json::object(),
                          const controller::Registry& laws = controller::default_registry());

}  // namespace arm::viewer
