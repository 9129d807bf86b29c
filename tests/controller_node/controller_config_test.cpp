// The controller's configuration (controller/node/controller_config.hpp): the scenario section's
// reader takes every key, keeps the defaults of absent ones, and refuses an unknown key, a value
// of the wrong type and a value out of range with an error naming the file and the key path;
// validate() names a field by the caller's names (a flag for a command line's value).
#include "controller_config.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "arm/model/loaders.hpp"
#include "arm/model/yaml_reading.hpp"

namespace arm::controller {
namespace {

model::Model two_link() {
  return model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"}).model;
}

// The section as a scenario file's `controller:` key, in file "s.yaml".
ControllerConfig read(const std::string& yaml) {
  return read_controller_config({YAML::Load(yaml), "s.yaml", "controller"}, two_link(), 1e-3);
}

// The error text of reading `yaml` ("" if it reads).
std::string error_of(const std::string& yaml) {
  try {
    (void)read(yaml);
  } catch (const model::ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(ControllerConfig, ReadsEveryKeyAndKeepsTheDefaultsOfAbsentOnes) {
  const ControllerConfig c = read(
      "{law: pd_gravity, gains: {kp: 20, kd: [3, 0.5]}, state_timeout: 0.2, max_state_jump: 50,"
      " max_torque_jump: 7, status_period: 0.05, lyapunov_every: 10, envelope_domain: 2,"
      " disturbance_bound: 0.1, set_point: [0.3, -0.2], lyapunov_floor: 1.0e-15,"
      " stall: {velocity: 0.02, dwell: 0.4, resend_period: 0}, rest: {speed: 2.0e-3},"
      " model_error: {scale: 1.5, payload_mass: 0.5, payload_com: [0, 0, -0.1]},"
      " guard: {violations: 4}}");
  // Values are read as written: exact comparisons.
  EXPECT_EQ(c.law, "pd_gravity");
  EXPECT_EQ(c.parameters.at("kp"), (std::vector<double>{20.0}));
  EXPECT_EQ(c.parameters.at("kd"), (std::vector<double>{3.0, 0.5}));
  EXPECT_EQ(c.state_timeout, 0.2);
  EXPECT_EQ(c.max_state_jump, 50);
  EXPECT_EQ(c.max_torque_jump, 7.0);
  EXPECT_EQ(c.status_period, 0.05);
  EXPECT_EQ(c.lyapunov_every, 10);
  EXPECT_EQ(c.envelope_domain, 2.0);
  EXPECT_EQ(c.disturbance_bound, 0.1);
  EXPECT_EQ(c.set_point, (std::vector<double>{0.3, -0.2}));
  EXPECT_EQ(c.lyapunov_monitor.absolute_floor, 1.0e-15);
  EXPECT_EQ(c.stall.velocity_threshold, 0.02);
  EXPECT_EQ(c.stall.dwell_time, 0.4);
  EXPECT_EQ(c.stall.sigma_threshold, StallOptions{}.sigma_threshold);
  EXPECT_EQ(c.stall_resend_period, 0.0);
  EXPECT_EQ(c.rest.speed, 2.0e-3);
  EXPECT_EQ(c.rest.dwell, RestDetectorOptions{}.dwell);
  EXPECT_EQ(c.model_error.scale, 1.5);
  EXPECT_EQ(c.model_error.payload_mass, 0.5);
  EXPECT_EQ(c.model_error.payload_com, Eigen::Vector3d(0.0, 0.0, -0.1));
  ASSERT_TRUE(c.guard.has_value());
  EXPECT_EQ(c.guard->violations, 4);
  EXPECT_EQ(c.guard->law, CertificateGuardOptions{}.law);

  const ControllerConfig defaults = read("{}");
  EXPECT_EQ(defaults.law, "");
  EXPECT_EQ(defaults.state_timeout, ControllerConfig{}.state_timeout);
  EXPECT_EQ(defaults.lyapunov_every, 1);
  EXPECT_FALSE(defaults.guard.has_value());
  EXPECT_EQ(defaults.registry, nullptr);
}

struct Bad {
  const char* name;
  const char* yaml;
  std::vector<std::string> expect;  // substrings of the error, the key path first
};

class ControllerConfigRefuses : public ::testing::TestWithParam<Bad> {};

TEST_P(ControllerConfigRefuses, NamingTheKeyPath) {
  const std::string error = error_of(GetParam().yaml);
  ASSERT_FALSE(error.empty()) << "read without an error";
  EXPECT_EQ(error.rfind("s.yaml: ", 0), 0U) << error;
  for (const auto& part : GetParam().expect) {
    EXPECT_NE(error.find(part), std::string::npos) << "'" << part << "' not in: " << error;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Keys, ControllerConfigRefuses,
    ::testing::Values(
        // unknown keys, at each level
        Bad{"unknown_key", "{lw: pd_gravity}", {"'controller.lw'", "unknown key", "allowed here"}},
        Bad{"unknown_stall_key",
            "{stall: {speed: 1}}",
            {"'controller.stall.speed'", "unknown key"}},
        Bad{"unknown_gain",
            "{law: pd_gravity, gains: {kq: 3}}",
            {"'controller.gains.kq'", "no parameter 'kq'", "kp, kd"}},
        // wrong types
        Bad{"timeout_text",
            "{state_timeout: soon}",
            {"'controller.state_timeout'", "finite number"}},
        Bad{"law_list", "{law: [pd_gravity]}", {"'controller.law'", "must be a string"}},
        Bad{"set_point_scalar", "{set_point: 0.5}", {"'controller.set_point'", "must be a list"}},
        Bad{"envelope_text",
            "{guard: {envelope: maybe}}",
            {"'controller.guard.envelope'", "true or false"}},
        // values out of range
        Bad{"timeout_zero", "{state_timeout: 0}", {"'controller.state_timeout'", "> 0"}},
        Bad{"every_zero", "{lyapunov_every: 0}", {"'controller.lyapunov_every'", "whole number"}},
        Bad{"every_fraction",
            "{lyapunov_every: 2.5}",
            {"'controller.lyapunov_every'", "whole number"}},
        Bad{"jump_zero", "{max_state_jump: 0}", {"'controller.max_state_jump'", "whole number"}},
        Bad{"disturbance_negative",
            "{disturbance_bound: -1}",
            {"'controller.disturbance_bound'", ">= 0"}},
        Bad{"gain_negative",
            "{law: pd_gravity, gains: {kp: -3}}",
            {"'controller.gains'", "refuses", "kp"}},
        Bad{"set_point_size",
            "{set_point: [1, 2, 3]}",
            {"'controller.set_point'", "3 entries", "2 joints"}},
        Bad{"resend_negative",
            "{stall: {resend_period: -1}}",
            {"'controller.stall.resend_period'", ">= 0"}},
        Bad{"scale_big",
            "{model_error: {scale: 1000}}",
            {"'controller.model_error.scale'", "(0, 100]"}},
        Bad{"com_far",
            "{model_error: {payload_com: [0, 0, 3]}}",
            {"'controller.model_error.payload_com'", "at most 2 m"}},
        Bad{"unknown_law", "{law: magic}", {"'controller.law'", "unknown law 'magic'"}}),
    [](const ::testing::TestParamInfo<Bad>& p) { return std::string(p.param.name); });

TEST(ControllerConfig, ValidateNamesTheKeyByDefaultAndTheCallersNameOtherwise) {
  ControllerConfig c;
  c.rest.speed = -1.0;
  const model::Model robot = two_link();
  try {
    c.validate(robot);
    FAIL() << "a negative rest speed validated";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "controller.rest.speed: must be > 0 rad/s, got -1");
  }
  try {
    c.validate(robot,
               [](const std::string& key) { return key == "rest.speed" ? "--rest-speed" : key; });
    FAIL() << "a negative rest speed validated";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--rest-speed: must be > 0 rad/s, got -1");
  }
  c.rest = {};
  c.set_point = {0.1};
  EXPECT_THROW(c.validate(robot), std::invalid_argument) << "one entry for two joints";
  c.set_point = {0.1, 0.2};
  EXPECT_NO_THROW(c.validate(robot));
}

}  // namespace
}  // namespace arm::controller
