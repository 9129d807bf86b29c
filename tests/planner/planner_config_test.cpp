// The planner's configuration (planner/node/planner_config.hpp): the scenario section's reader
// takes every key, keeps the defaults of absent ones, turns the supervisor on with its key, and
// refuses an unknown key, a value of the wrong type and a value out of range with an error
// naming the file and the key path; validate() names a field by the caller's names.
#include "planner_config.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "arm/controller/registry.hpp"
#include "arm/model/loaders.hpp"
#include "arm/model/yaml_reading.hpp"

namespace arm::planner {
namespace {

model::Model panda() {
  return model::load_robot("panda", {std::filesystem::path(ARM_SHARE_DIR) / "robots"}).model;
}

PlannerConfig read(const std::string& yaml) {
  return read_planner_config({YAML::Load(yaml), "s.yaml", "planner"},
                             controller::default_registry(), panda(), 1e-3);
}

std::string error_of(const std::string& yaml) {
  try {
    (void)read(yaml);
  } catch (const model::ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(PlannerConfig, ReadsEveryKeyAndKeepsTheDefaultsOfAbsentOnes) {
  const PlannerConfig c = read(
      "{resend_period: 0.1, knot_interval: 1.0e-4, acceleration_limit: 3, trajectory_lead: 0.2,"
      " supervisor: {time_limit: 2, reselects: 0, params: {range: 0.5}}}");
  // Values are read as written: exact comparisons.
  EXPECT_EQ(c.gradient_law, "gradient");
  EXPECT_EQ(c.tracking_law, "computed_torque");
  EXPECT_EQ(c.resend_period, 0.1);
  EXPECT_EQ(c.knot_interval, 1.0e-4);
  EXPECT_EQ(c.acceleration_limit, 3.0);
  EXPECT_EQ(c.trajectory_lead, 0.2);
  EXPECT_TRUE(c.supervisor.enabled) << "the supervisor: key turns it on";
  EXPECT_EQ(c.supervisor.time_limit, 2.0);
  EXPECT_EQ(c.supervisor.reselects, 0);
  EXPECT_EQ(c.supervisor.max_attempts, SupervisorOptions{}.max_attempts);
  ASSERT_EQ(c.supervisor.params.size(), 1U);
  EXPECT_EQ(c.supervisor.params[0].first, "range");
  EXPECT_FALSE(read("{}").supervisor.enabled);
}

struct Bad {
  const char* name;
  const char* yaml;
  std::vector<std::string> expect;  // substrings of the error, the key path first
};

class PlannerConfigRefuses : public ::testing::TestWithParam<Bad> {};

TEST_P(PlannerConfigRefuses, NamingTheKeyPath) {
  const std::string error = error_of(GetParam().yaml);
  ASSERT_FALSE(error.empty()) << "read without an error";
  EXPECT_EQ(error.rfind("s.yaml: ", 0), 0U) << error;
  for (const auto& part : GetParam().expect) {
    EXPECT_NE(error.find(part), std::string::npos) << "'" << part << "' not in: " << error;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Keys, PlannerConfigRefuses,
    ::testing::Values(
        Bad{"unknown_key", "{method: rrt}", {"'planner.method'", "unknown key"}},
        Bad{"unknown_supervisor_key",
            "{supervisor: {handback: 1}}",
            {"'planner.supervisor.handback'", "unknown key"}},
        Bad{"resend_text", "{resend_period: often}", {"'planner.resend_period'", "finite number"}},
        Bad{"law_list", "{law: [gradient]}", {"'planner.law'", "must be a string"}},
        Bad{"knot_negative", "{knot_interval: -1}", {"'planner.knot_interval'", ">= 0"}},
        Bad{"lead_negative", "{trajectory_lead: -0.1}", {"'planner.trajectory_lead'", ">= 0"}},
        Bad{"attempts_fraction",
            "{supervisor: {max_attempts: 2.5}}",
            {"'planner.supervisor.max_attempts'", "whole number"}},
        Bad{"unknown_planner",
            "{supervisor: {planner: Dijkstra}}",
            {"'planner.supervisor.planner'", "unknown planner 'Dijkstra'"}},
        Bad{"unknown_law", "{tracking_law: magic}", {"'planner.tracking_law'", "unknown law"}},
        Bad{"gain_refused",
            "{law: gradient, gains: {kq: 1}}",
            {"'planner.gains.kq'", "no parameter 'kq'"}}),
    [](const ::testing::TestParamInfo<Bad>& p) { return std::string(p.param.name); });

TEST(PlannerConfig, ValidateNamesTheKeyByDefaultAndTheCallersNameOtherwise) {
  PlannerConfig c;
  c.resend_period = -1.0;
  try {
    c.validate();
    FAIL() << "a negative re-send period validated";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "planner.resend_period: must be >= 0 s (0 = never), got -1");
  }
  try {
    c.validate([](const std::string&) { return std::string("--resend-period"); });
    FAIL() << "a negative re-send period validated";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--resend-period: must be >= 0 s (0 = never), got -1");
  }
  c.resend_period = 0.0;
  EXPECT_NO_THROW(c.validate());
}

}  // namespace
}  // namespace arm::planner
