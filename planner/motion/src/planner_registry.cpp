// The one table of OMPL planners: a new planner is one entry here (its name, whether it is
// asymptotically optimal, a description with its reference, and how to make it). The header
// stays OMPL-free; make_planner (ompl_support.hpp) is defined here from the same table.
#include "arm/planner/planner_registry.hpp"

#include <fmt/format.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include <limits>
#include <stdexcept>

#include "arm/planner/ompl_support.hpp"

namespace arm::planner {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

struct PlannerEntry {
  PlannerInfo info;
  ob::PlannerPtr (*make)(const ob::SpaceInformationPtr& si);
};

template <class P>
ob::PlannerPtr make_default(const ob::SpaceInformationPtr& si) {
  return std::make_shared<P>(si);
}

const std::vector<PlannerEntry>& planner_table() {
  static const std::vector<PlannerEntry> table = {
      {{"RRTConnect", false, "bidirectional RRT (Kuffner and LaValle 2000)"},
       make_default<og::RRTConnect>},
      {{"RRT", false, "rapidly-exploring random tree (LaValle 1998)"}, make_default<og::RRT>},
      {{"RRTstar", true, "asymptotically optimal RRT (Karaman and Frazzoli 2011)"},
       make_default<og::RRTstar>},
      {{"PRM", false, "probabilistic roadmap (Kavraki et al. 1996)"}, make_default<og::PRM>},
      {{"PRMstar", true, "asymptotically optimal PRM (Karaman and Frazzoli 2011)"},
       make_default<og::PRMstar>},
      {{"LazyPRMstar", true,
        "PRM* that checks edges only on candidate paths (Bohlin and Kavraki 2000)"},
       make_default<og::LazyPRMstar>},
      // OMPL 1.5's BIT* defaults to k-nearest and then insists on the name "kBITstar".
      {{"BITstar", true, "batch informed trees (Gammell, Srinivasa and Barfoot 2015)"},
       [](const ob::SpaceInformationPtr& si) -> ob::PlannerPtr {
         return std::make_shared<og::BITstar>(si, "kBITstar");
       }},
      {{"KPIECE1", false, "kinematic interior-exterior cell exploration (Sucan and Kavraki 2009)"},
       make_default<og::KPIECE1>},
  };
  return table;
}

}  // namespace

const std::vector<PlannerInfo>& known_planners() {
  static const std::vector<PlannerInfo> planners = [] {
    std::vector<PlannerInfo> out;
    for (const auto& e : planner_table()) out.push_back(e.info);
    return out;
  }();
  return planners;
}

ob::PlannerPtr make_planner(const std::string& name, const ob::SpaceInformationPtr& si) {
  for (const auto& e : planner_table()) {
    if (e.info.name == name) return e.make(si);
  }
  throw std::invalid_argument(
      fmt::format("unknown planner '{}'; known planners: {}", name, known_planner_list()));
}

const PlannerInfo* find_planner(std::string_view name) {
  for (const auto& info : known_planners()) {
    if (info.name == name) return &info;
  }
  return nullptr;
}

std::string known_planner_list() {
  std::string out;
  for (const auto& info : known_planners()) {
    if (!out.empty()) out += ", ";
    out += info.name;
  }
  return out;
}

const std::vector<PipelineParameter>& pipeline_parameters() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  static const std::vector<PipelineParameter> parameters = {
      {"optimize_time", "s", 0.0, 0.0, inf,
       "asymptotically optimal planners: time spent improving after the first exact solution "
       "(within time_limit)"},
      {"simplify", "-", 1.0, 0.0, 1.0, "1: shortcut and reduce the path's vertices, 0: keep it"},
      {"simplify_time", "s", 0.5, 0.0, inf, "budget of the path simplification"},
      {"velocity_scale", "-", 1.0, 1e-3, 1.0,
       "fraction of each joint's velocity limit (the model's velocity_limit) the trajectory uses"},
      {"acceleration_scale", "-", 1.0, 1e-3, 1.0,
       "fraction of each joint's acceleration limit the trajectory uses"},
      {"acceleration_limit", "rad/s^2", 0.0, 0.0, inf,
       "if > 0: one acceleration limit for every joint, replacing the planner's per-joint ones"},
      {"ik_restarts", "-", 50.0, 0.0, 10000.0,
       "task goals: random restarts of the inverse kinematics after the initial guess"},
      {"ik_seed", "-", 1.0, 0.0, 4294967295.0, "task goals: seed of the IK restarts"},
  };
  return parameters;
}

const PipelineParameter* find_pipeline_parameter(std::string_view name) {
  for (const auto& p : pipeline_parameters()) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

}  // namespace arm::planner
