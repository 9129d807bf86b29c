// arm-model: prints the model quantities of a shipped or given robot at one joint state.
//   arm-model panda --q 0,0.3,0,-1.5,0,1.8,0.8 --qd 0.1,0,0,0,0,0,0 [--json]
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "arm/messages/command_line.hpp"
#include "arm/model/loaders.hpp"
#include "report.hpp"

namespace {

Eigen::VectorXd to_vector(const std::vector<double>& v, int n) {
  if (v.empty()) return Eigen::VectorXd::Zero(n);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{
      "Prints frames, Jacobian, M(q), B(q,qd)qd, k(q), inverse dynamics, energy and "
      "regressor of a robot at one joint state."};
  std::string robot;
  std::vector<double> q, qd, qdd;
  bool json = false, list = false;
  int bounds = 0;
  std::string dir;
  app.add_option("robot", robot,
                 "shipped robot name (see --list), path to a robot .yaml file, or path to a bare "
                 ".urdf (default actuator data, marked ASSUMED)");
  app.add_option("--q", q, "joint positions [rad or m], comma separated (default: zeros)")
      ->delimiter(',');
  app.add_option("--qd", qd, "joint velocities [rad/s or m/s] (default: zeros)")->delimiter(',');
  app.add_option("--qdd", qdd, "joint accelerations for inverse dynamics (default: zeros)")
      ->delimiter(',');
  app.add_option("--bounds", bounds, "also sample nu_M and mu_M over this many configurations")
      ->check(CLI::Range(0, 10000000));
  app.add_option("--robots-dir", dir, "extra directory to search for robot files");
  app.add_flag("--json", json, "print JSON instead of text");
  app.add_flag("--list", list, "list the shipped robots and exit");
  if (const auto rc = arm::messages::parse_command_line(app, "arm-model", argc, argv)) return *rc;

  try {
    const auto dirs = arm::model::robot_search_path(dir);
    if (list) {
      for (const auto& name : arm::model::list_robots(dirs)) fmt::print("{}\n", name);
      return 0;
    }
    if (robot.empty()) {
      fmt::print(stderr, "arm-model: error: name a robot (arm-model --list shows them)\n");
      return 2;
    }
    const auto description = arm::model::load_robot(robot, dirs);
    const int n = description.model.dof();
    const auto report = arm::tools::compute_report(description, to_vector(q, n), to_vector(qd, n),
                                                   to_vector(qdd, n), bounds);
    if (json) {
      std::cout << arm::tools::to_json(report).dump(2) << "\n";
    } else {
      std::cout << arm::tools::to_text(report);
    }
  } catch (const arm::model::ModelError& e) {
    fmt::print(stderr, "arm-model: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-model: internal error: {} (please report it with the command line)\n",
               e.what());
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arm-model: internal error: %s (please report it with the command line)\n",
                 e.what());
  } catch (...) {
    std::fprintf(stderr, "arm-model: internal error (please report it with the command line)\n");
  }
  return 1;
}
