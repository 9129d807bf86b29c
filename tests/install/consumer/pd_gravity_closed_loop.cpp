// PD plus gravity (Koditschek (1987), eq. 20, Theorem 3) on the installed planar 2-link, in
// process: the installed headers, libraries and robot files, nothing of the source tree.
// Prints the joint error at the start and after 3 s; exit 0 when the law configured and ran.
#include <cstdio>

#include "arm/controller/registry.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/plant.hpp"

int main() {
  using namespace arm;
  const model::RobotDescription robot = model::load_robot("planar_2link", {ROBOTS_DIR});
  plant::PlantOptions options;
  options.motors = false;
  options.friction = false;
  plant::Plant plant(robot, options);
  const auto law = controller::default_registry().create("pd_gravity");
  controller::ControlContext context;
  context.model = robot.model;
  context.dt = options.dt;
  const controller::ConfigureResult r = law->configure(context, {{"kp", {40.0}}, {"kd", {8.0}}});
  if (!r.ok) {
    std::fprintf(stderr, "configure: %s\n", r.reason.c_str());
    return 1;
  }
  const Eigen::Vector2d goal(0.5, -0.3);
  const controller::Reference ref{goal, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), {}, {}};
  const double e0 = (plant.measurement().q - goal).norm();
  for (int k = 0; k < 3000; ++k) {
    const plant::Measurement& y = plant.measurement();
    const controller::JointState s{plant.time(), y.q, y.qd};
    if (k == 0) law->activate(s, ref);
    plant.step({plant::InputMode::kTorque, law->compute(s, ref)});
  }
  std::printf("error %.6f %.6f\n", e0, (plant.measurement().q - goal).norm());
  return 0;
}
