// The plugin's law registers under its name and brings the planar 2-link arm (gravity, coupled
// M(q); the installed robot file) to a set point in process on the plant library, certified on
// every report, with V never rising. Exit 0 when every check passes; each failure is printed.
#include <algorithm>
#include <cstdio>

#include "arm/controller/plugin.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/plant.hpp"

int main() {
  using namespace arm;
  int failures = 0;
  const auto check = [&](bool ok, const char* what) {
    std::printf("%s: %s\n", ok ? "ok" : "FAIL", what);
    failures += ok ? 0 : 1;
  };
  check(arm_controller_plugin_interface_version() == controller::kPluginInterfaceVersion,
        "the plugin reports the interface version it was built against");
  controller::Registry registry;
  arm_controller_plugin_register(&registry);
  check(registry.names() == std::vector<std::string>{"bounded_spring_pd"},
        "it registers exactly bounded_spring_pd");

  const model::RobotDescription robot = model::load_robot("planar_2link", {ROBOTS_DIR});
  plant::PlantOptions options;  // the rigid arm of Koditschek (1987)'s eq. 15
  options.motors = false;
  options.friction = false;
  options.saturation = false;
  options.joint_limits = false;
  plant::Plant plant(robot, options);
  plant.set_state(Eigen::Vector2d(0.3, -0.4), Eigen::Vector2d(0.5, 0.5));
  const auto law = registry.create("bounded_spring_pd");
  controller::ControlContext context;
  context.model = robot.model;
  context.robot_model = robot.model;
  context.dt = options.dt;
  // Damping ratios ~0.6 on the 2-link's inertias (M11 ~ 0.36, M22 ~ 0.017 kg m^2).
  const controller::ConfigureResult r =
      law->configure(context, {{"kp", {20.0, 10.0}}, {"kd", {3.0, 0.5}}, {"width", {0.3}}});
  check(r.ok, "it configures on planar_2link");
  if (!r.ok) {
    std::printf("  %s\n", r.reason.c_str());
    return 1;
  }
  const Eigen::Vector2d goal(0.8, 0.2);
  const controller::Reference ref{goal, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), {}, {}};
  const double e0 = (plant.measurement().q - goal).cwiseAbs().maxCoeff();
  double v0 = 0.0, lowest = 0.0, rise = 0.0;
  bool certified = true;
  for (int k = 0; k <= 4000; ++k) {  // 4 s at 1 ms
    const plant::Measurement& y = plant.measurement();
    const controller::JointState s{plant.time(), y.q, y.qd};
    if (k == 0) law->activate(s, ref);
    const Eigen::VectorXd tau = law->compute(s, ref);
    const controller::LyapunovReport v = law->lyapunov(s, ref);
    certified = certified && v.certified;
    if (k == 0) v0 = lowest = v.value;
    lowest = std::min(lowest, v.value);
    rise = std::max(rise, v.value - lowest);
    plant.step({plant::InputMode::kTorque, tau});
  }
  const double e = (plant.measurement().q - goal).cwiseAbs().maxCoeff();
  std::printf("error %.3g rad -> %.3g rad, V(0) = %.4g J, largest rise of V %.3g J\n", e0, e, v0,
              rise);
  check(certified, "every report is certified (set point, exact gravity)");
  // The slow mode decays at ~4/s: after 4 s the error is far below 1e-3 of the start's.
  check(e < 1e-3 * e0, "the error fell below 1e-3 of the start's");
  // The plant steps semi-implicitly; with damping V falls every step (the project's conformance
  // suite measures rises of 0 for such laws); 1e-6 V(0) is the margin for rounding.
  check(rise <= 1e-6 * v0, "V never rose by more than 1e-6 V(0)");
  return failures == 0 ? 0 : 1;
}
