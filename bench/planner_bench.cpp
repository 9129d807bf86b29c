// Planning time of the motion planner (plan + simplify + re-check + time-parameterize) against
// OMPL's plain pipeline on the same queries: a SimpleSetup with the same state space, the same
// collision checker and motion validator, the same planner and seed, solve() only (no
// simplification, no time parameterization). 100 reproducible random queries on the Panda among the
// five obstacles of tests/planner/motion/motion_scene.hpp, every planner, single-threaded (PRM and
// its variants run OMPL's solution-check thread beside the roadmap), time limit 1 s.
//   planner_bench [--queries N] [--time-limit S] [--planners A,B,...]
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/geometric/SimpleSetup.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "arm/model/loaders.hpp"
#include "arm/planner/motion_planner.hpp"
#include "arm/planner/ompl_support.hpp"
#include "arm/planner/planner_registry.hpp"
#include "bench_report.hpp"
#include "motion_scene.hpp"

namespace {

using arm::planner::MotionPlanner;
using arm::planner::PlanRequest;
using arm::planner::PlanResult;

struct Stats {
  std::vector<double> times;  // [s] per query, failures at the time they took
  int successes = 0;
  double waypoints = 0.0, duration = 0.0, length = 0.0;  // sums over successes
};

double quantile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int count = 100;
  double time_limit = 1.0;
  std::vector<std::string> planners;
  for (const auto& info : arm::planner::known_planners()) planners.push_back(info.name);
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--queries" && i + 1 < argc) {
      count = std::atoi(argv[++i]);
    } else if (arg == "--time-limit" && i + 1 < argc) {
      time_limit = std::atof(argv[++i]);
    } else if (arg == "--planners" && i + 1 < argc) {
      planners = split(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "planner_bench: error: unknown argument '%s'\nusage: planner_bench "
                   "[--queries N] [--time-limit S] [--planners A,B,...]\n",
                   arg.c_str());
      return 2;
    }
  }
  for (const auto& name : planners) {
    if (arm::planner::find_planner(name) == nullptr) {
      std::fprintf(stderr, "planner_bench: error: unknown planner '%s'; known planners: %s\n",
                   name.c_str(), arm::planner::known_planner_list().c_str());
      return 2;
    }
  }

  const auto robot = arm::model::load_robot("panda", {std::string(ARM_SHARE_DIR) + "/robots"});
  const auto& model = robot.model;
  const auto scene = arm::planner::testing::panda_scene();
  arm::planner::MotionPlannerOptions options;
  options.acceleration_limits = arm::planner::panda_acceleration_limits();
  MotionPlanner planner(model, options);
  planner.checker().set_obstacles(scene);
  const auto queries = arm::planner::testing::queries(model, scene, count, 20261213);

  std::printf(
      "planner_bench: %d reproducible random queries on the Panda among %zu obstacles, margin %.3g "
      "m, "
      "time limit %.3g s, single-threaded\n",
      count, scene.size(), planner.checker().margin(), time_limit);
  std::printf("machine: %s, %d CPUs available; %s\n\n", arm::bench::cpu_model().c_str(),
              arm::bench::processors(), arm::bench::now().c_str());
  std::printf("%-12s | %9s %9s %8s | %9s %9s %8s | %6s | %5s %7s %7s\n", "planner", "ours med",
              "ours p90", "success", "OMPL med", "OMPL p90", "success", "ratio", "wayp", "dur [s]",
              "len");
  std::printf("%-12s | %9s %9s %8s | %9s %9s %8s | %6s | %5s %7s %7s\n", "", "[ms]", "[ms]", "[%]",
              "[ms]", "[ms]", "[%]", "med", "mean", "mean", "[rad]");

  namespace ob = ompl::base;
  namespace og = ompl::geometric;
  for (const auto& name : planners) {
    Stats ours, peer;
    for (int k = 0; k < count; ++k) {
      const auto& [start, goal] = queries[static_cast<std::size_t>(k)];
      PlanRequest request;
      request.planner = name;
      request.q_start = start;
      request.q_goal = goal;
      request.obstacles = scene;
      request.time_limit = time_limit;
      request.seed = static_cast<std::uint32_t>(k + 1);
      const auto out = planner.plan(request);
      ours.times.push_back(out.time_spent);
      if (out.result == PlanResult::kSuccess) {
        ++ours.successes;
        ours.waypoints += out.num_waypoints;
        ours.duration += out.trajectory_duration;
        ours.length += out.path_length;
      }

      // The peer: OMPL's SimpleSetup, same checker, same seed, solve only.
      arm::planner::seed_ompl(static_cast<std::uint32_t>(k + 1));
      const auto t0 = std::chrono::steady_clock::now();
      const auto si = arm::planner::make_space_information(planner.checker());
      og::SimpleSetup setup(si);
      ob::ScopedState<> s(si->getStateSpace()), g(si->getStateSpace());
      arm::planner::from_eigen(start, s.get());
      arm::planner::from_eigen(goal, g.get());
      setup.setStartAndGoalStates(s, g);
      auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
      objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
      setup.setOptimizationObjective(objective);
      setup.setPlanner(arm::planner::make_planner(name, si));
      const auto status = setup.solve(time_limit);
      peer.times.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (status == ob::PlannerStatus::EXACT_SOLUTION) ++peer.successes;
    }
    const double n = std::max(ours.successes, 1);
    const double ours_median = quantile(ours.times, 0.5), peer_median = quantile(peer.times, 0.5);
    std::printf("%-12s | %9.1f %9.1f %8.1f | %9.1f %9.1f %8.1f | %6.2f | %5.1f %7.2f %7.2f\n",
                name.c_str(), 1e3 * ours_median, 1e3 * quantile(ours.times, 0.9),
                100.0 * ours.successes / count, 1e3 * peer_median, 1e3 * quantile(peer.times, 0.9),
                100.0 * peer.successes / count, ours_median / peer_median, ours.waypoints / n,
                ours.duration / n, ours.length / n);
    std::fflush(stdout);
  }
  std::printf(
      "\nours: plan + simplify + validity re-check + time parameterization (MotionPlanner::plan, "
      "including request checks); OMPL: SimpleSetup::solve with the same checker; ratio: "
      "ours / OMPL median. Times of failed queries count as measured (about the limit).\n");
  return 0;
}
