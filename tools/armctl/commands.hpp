// armctl's commands, each a request on the bus and the wait for its answer; an exit code back
// (kDone, kRefused, kSilent) or a Failure thrown.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "arm/controller/registry.hpp"
#include "bus.hpp"
#include "requests.hpp"

namespace arm::armctl {

// The goal as the command line has it: obstacles as text ("sphere:x,y,z,r", ...).
struct GoalRequest {
  arm::requests::GoalRequest request;
  std::vector<std::string> obstacles;
};

/// The laws of `registry` (default_registry() plus the --plugin laws) with their parameters;
/// `only` non-empty: that law only (an unknown name is a usage error naming the known ones).
int cmd_laws(const std::string& only, const arm::controller::Registry& registry);
int cmd_status(Bus& bus);
int cmd_select(Bus& bus, int action, const std::string& law, const std::vector<std::string>& gains,
               std::optional<double> at, bool sim_clock);
int cmd_set_point(Bus& bus, const std::vector<double>& q);
int cmd_goal(Bus& bus, GoalRequest cli);
int cmd_objective(Bus& bus, const std::string& file, const std::string& robot);
int cmd_sim(Bus& bus, int action, int steps);
int cmd_payload(Bus& bus, double mass, const std::vector<double>& com);

}  // namespace arm::armctl
