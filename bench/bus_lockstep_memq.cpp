// bus_lockstep_memq: the peer of the two-process lockstep throughput benchmark. The same closed
// loop, PlantNode (lockstep) and ControllerNode (lockstep, computed_torque) on one lcm::LCM over
// memq:// in one thread (as tests/controller_node/controller_node_memq_test.cpp builds them), so
// every encode, decode, dispatch and node rule runs, and only the bus between two processes is
// missing. Also times Plant::step alone on the same plant (arm at rest, gravity held), the
// bound no loop can beat. Prints one RESULT line for bench/bus_bench.sh:
//   RESULT cycles/<label> cps=<states per second> cycles=<states> seconds=<wall> step_us=<step>
//   bus_lockstep_memq --label memq_rigid --scenario rigid.yaml --steps 20000
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "arm/model/data.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/fallback.hpp"
#include "arm/plant/plant.hpp"
#include "arm/plant/plant_options.hpp"
#include "bus_stats.hpp"
#include "controller_node.hpp"
#include "plant_node.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// [us] the median of `reps` timings of `steps` plant steps each, at rest under gravity hold.
double time_plant_step(const arm::model::RobotDescription& robot,
                       const arm::plant::PlantOptions& options, const Eigen::VectorXd& q0,
                       int steps, int reps) {
  arm::plant::Plant plant(robot, options);
  arm::model::Data data(robot.model);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(q0.size());
  arm::plant::FallbackOptions hold;
  hold.kp = 30.0;
  hold.kd = 3.0;
  hold.gravity = true;
  arm::plant::Input in;
  in.mode = arm::plant::InputMode::kTorque;
  std::vector<double> per_step;
  for (int r = 0; r < reps; ++r) {
    plant.set_state(q0, zero);
    const auto t0 = Clock::now();
    for (int k = 0; k < steps; ++k) {
      const auto& m = plant.measurement();
      in.value = arm::plant::fallback_torque(robot.model, data, hold, q0, m.q, m.qd);
      plant.step(in);
    }
    per_step.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count() /
                       steps);
  }
  return arm::bench::median(per_step);
}

int run(int argc, char** argv) {
  CLI::App app{
      "Lockstep closed loop of PlantNode and ControllerNode (computed_torque) in one process over "
      "memq://: cycles per second, the peer of the two-process run over udpm://."};
  std::string label = "memq", robot_name = "panda", scenario;
  int steps = 20000;
  double kp = 100.0, kd = 20.0;
  std::vector<double> set_point;
  app.add_option("--label", label, "name of the result line (cycles/<label>)");
  app.add_option("--robot", robot_name, "robot")->capture_default_str();
  app.add_option("--scenario", scenario, "scenario file whose plant: section is used");
  app.add_option("--steps", steps, "closed-loop cycles (plant steps) to run")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--kp", kp, "[1/s^2] computed_torque kp, every joint")->capture_default_str();
  app.add_option("--kd", kd, "[1/s] computed_torque kd, every joint")->capture_default_str();
  app.add_option("--set-point", set_point, "[rad] the controller's set-point (default: start q)")
      ->delimiter(',');
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    fmt::print(stderr,
               "bus_lockstep_memq: error: {} (bus_lockstep_memq --help shows the options)\n",
               e.what());
    return 2;
  }

  const arm::model::RobotDescription robot =
      arm::model::load_robot(robot_name, arm::model::robot_search_path(""));
  arm::plant::PlantOptions plant_options;
  if (!scenario.empty()) plant_options = arm::plant::load_plant_options(scenario, "plant");

  lcm::LCM lcm("memq://");
  if (!lcm.good()) {
    fmt::print(stderr, "bus_lockstep_memq: error: cannot open memq://\n");
    return 3;
  }
  arm::controller::ControllerNodeOptions c;
  c.prefix = "bench";
  c.clock = arm::controller::ControllerClock::kLockstep;
  c.law = "computed_torque";
  c.parameters = {{"kp", {kp}}, {"kd", {kd}}};
  c.set_point = set_point;
  c.dt = plant_options.dt;
  c.sender_id = 5151;
  c.log = false;
  arm::controller::ControllerNode controller(lcm, robot, c);

  arm::plant::PlantNodeOptions p;
  p.prefix = "bench";
  p.clock = arm::plant::ClockMode::kLockstep;
  p.duration = static_cast<double>(steps) * plant_options.dt;
  p.sender_id = 4242;
  p.resend_interval = 1.0;  // memq loses nothing
  p.log_refusals = false;
  arm::plant::PlantNode plant(lcm, robot, plant_options, p);
  const Eigen::VectorXd q0 = plant.plant().measurement().q;

  fmt::print(stderr, "  {}: {} lockstep cycles in one process over memq://\n", label, steps);
  const auto t0 = Clock::now();
  const int rc = plant.run();
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (rc != 0) {
    fmt::print(stderr, "bus_lockstep_memq: error: the plant node stopped with {}: {}\n", rc,
               plant.summary_line());
    return 3;
  }
  const arm::plant::PlantNodeSummary s = plant.summary();
  if (controller.counters().law_faults != 0 || s.commands_refused != 0) {
    fmt::print(stderr, "bus_lockstep_memq: error: the loop was not clean: {}; {}\n",
               plant.summary_line(), controller.summary_line());
    return 3;
  }
  const double step_us = time_plant_step(robot, plant_options, q0, 2000, 3);
  const auto cycles = static_cast<double>(s.states_published);
  const arm::bench::ResultLine line{"cycles/" + label,
                                    {{"cps", cycles / seconds},
                                     {"cycles", cycles},
                                     {"seconds", seconds},
                                     {"resends", static_cast<double>(s.state_resends)},
                                     {"step_us", step_us}}};
  fmt::print("{}\n", line.str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bus_lockstep_memq: error: {}\n", e.what());
  }
  return 3;
}
