#include "conformance_support.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace arm::controller::conformance {

bool Recorder::expect(bool ok, const std::string& what) {
  if (!ok) {
    result_.passed = false;
    result_.failures.push_back(what);
  }
  return ok;
}

ControlContext context_for(const model::RobotDescription& robot) {
  ControlContext c;
  c.model = robot.model;
  c.robot_model = robot.model;
  c.dt = rigid_plant_options().dt;
  return c;
}

std::optional<Accepted> accepting_robot(ControlLaw& law, const ConformanceOptions& options,
                                        Recorder& rec) {
  std::string why;
  for (const char* name : {"planar_2link", "pendulum_1dof"}) {
    model::RobotDescription robot = model::load_robot(name, options.robot_dirs);
    ControlContext c = context_for(robot);
    const ConfigureResult r = law.configure(c, {});
    if (r.ok) return Accepted{std::move(robot), c};
    why += fmt::format(" {}: {};", name, r.reason);
  }
  rec.expect(false, fmt::format("'{}' runs on neither planar_2link nor pendulum_1dof with its "
                                "defaults:{}",
                                law.name(), why));
  return std::nullopt;
}

}  // namespace arm::controller::conformance
