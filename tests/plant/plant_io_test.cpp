// Passive energy behaviour, the sensor layer, and the plant's refusals of bad configuration.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "../model/test_support.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/plant/plant.hpp"

namespace arm::plant {
namespace {

using model::testing::load_shipped;

// Passive swing at 1 kHz for 10 s: no friction, no motors, no stops, tau = 0. Bullet's
// semi-implicit Euler does not conserve energy exactly but, being symplectic for a rigid
// pendulum, keeps the error bounded and oscillating rather than growing: we require the energy
// to stay within 2 % of the largest kinetic energy of the swing at every step, and the final
// error to be no larger than the worst over the first second times 1.5 (no secular growth).
TEST(PassiveSwing, EnergyDriftStaysBoundedOverTenSecondsAt1kHz) {
  const auto r = load_shipped("planar_2link");
  PlantOptions o;
  o.motors = false;
  o.friction = false;
  o.joint_limits = false;
  Plant plant(r, o);
  plant.set_state(Eigen::Vector2d(1.0, 0.5), Eigen::Vector2d::Zero());
  const double e0 = plant.mechanical_energy();
  model::Data data(r.model);
  double ke_max = 0.0, worst = 0.0, worst_first_second = 0.0, last = 0.0;
  for (int k = 0; k < 10000; ++k) {
    plant.step(Input{InputMode::kTorque, Eigen::Vector2d::Zero()});
    last = std::abs(plant.mechanical_energy() - e0);
    worst = std::max(worst, last);
    if (k < 1000) worst_first_second = worst;
    // The kinetic energy from the model library, as the scale of the swing.
    ke_max =
        std::max(ke_max, model::kinetic_energy(r.model, data, plant.truth().q, plant.truth().qd));
  }
  RecordProperty("energy_error_max_J", std::to_string(worst));
  EXPECT_LT(worst, 0.02 * ke_max) << "worst " << worst << " J of " << ke_max;
  std::printf("passive swing: energy error max %.3g J, %.3g of the largest kinetic energy %.3g J\n",
              worst, worst / ke_max, ke_max);
  EXPECT_LT(last, 1.5 * worst_first_second + 1e-9);
}

TEST(Sensors, DelayQuantizationAndNoiseAreWhatTheOptionsSay) {
  const auto r = load_shipped("pendulum_1dof");
  PlantOptions o;
  o.motors = false;
  o.friction = false;
  o.joint_limits = false;
  o.sensors.delay_steps = 3;
  o.sensors.joint_encoder_counts = 4096;
  Plant plant(r, o);
  std::vector<double> true_q;
  for (int k = 0; k < 20; ++k) {
    plant.step(Input{InputMode::kTorque, Eigen::VectorXd::Constant(1, 0.01)});
    true_q.push_back(plant.truth().q[0]);
    if (k >= 3) {
      const double res = 2.0 * M_PI / 4096;
      // Three steps late, and on the encoder's grid: within half a count of the true value.
      EXPECT_NEAR(plant.measurement().q[0], true_q[k - 3], 0.5 * res + 1e-15);
      EXPECT_NEAR(std::remainder(plant.measurement().q[0], res), 0.0, 1e-12);
    }
  }
  PlantOptions noisy = o;
  noisy.sensors = SensorOptions{};
  noisy.sensors.q_noise = 1e-3;
  noisy.sensors.seed = 9;
  Plant a(r, noisy), b(r, noisy);
  double sum_sq = 0.0;
  for (int k = 0; k < 2000; ++k) {
    a.step(Input{InputMode::kTorque, Eigen::VectorXd::Zero(1)});
    b.step(Input{InputMode::kTorque, Eigen::VectorXd::Zero(1)});
    ASSERT_EQ(a.measurement().q[0], b.measurement().q[0]);  // the same generator seed: repeatable
    const double e = a.measurement().q[0] - a.truth().q[0];
    sum_sq += e * e;
  }
  // Sample std dev of 2000 normal draws is within 10 % of sigma with probability > 0.999.
  EXPECT_NEAR(std::sqrt(sum_sq / 2000), 1e-3, 1e-4);
}

class PlantFile : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    const auto path = std::filesystem::temp_directory_path() /
                      (std::string("plant_options_") +
                       ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml");
    std::ofstream(path) << text;
    return path.string();
  }
  static std::string error(const std::string& file) {
    try {
      (void)load_plant_options(file, "plant");
    } catch (const PlantError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(PlantFile, ReadsEveryKey) {
  const auto f = write(
      "plant:\n  dt: 0.002\n  substeps: 4\n  motors: false\n  friction: false\n"
      "  sensors: {delay_steps: 2, q_noise: 0.001, seed: 5}\n  fallback: {kp: 10, kd: 2}\n");
  const PlantOptions o = load_plant_options(f, "plant");
  EXPECT_DOUBLE_EQ(o.dt, 0.002);
  EXPECT_EQ(o.substeps, 4);
  EXPECT_FALSE(o.motors);
  EXPECT_EQ(o.sensors.delay_steps, 2);
  EXPECT_EQ(o.sensors.seed, 5u);
  EXPECT_DOUBLE_EQ(o.fallback.kd, 2.0);
}

// plant.integrator: the two names are read, the default is the semi-implicit step, and any
// other value is refused naming file, key, the value and the names allowed.
TEST_F(PlantFile, ReadsTheIntegratorAndRefusesAnUnknownOneNamingFileAndKey) {
  EXPECT_EQ(load_plant_options(write("plant:\n  dt: 0.001\n"), "plant").integrator,
            Integrator::kSemiImplicitEuler);
  EXPECT_EQ(load_plant_options(write("plant:\n  integrator: rk4\n"), "plant").integrator,
            Integrator::kRk4);
  EXPECT_EQ(
      load_plant_options(write("plant:\n  integrator: semi_implicit_euler\n"), "plant").integrator,
      Integrator::kSemiImplicitEuler);
  const auto bad = write("plant:\n  integrator: rk45\n");
  const std::string e = error(bad);
  EXPECT_NE(e.find(bad), std::string::npos) << e;
  EXPECT_NE(e.find("plant.integrator"), std::string::npos) << e;
  EXPECT_NE(e.find("rk45"), std::string::npos) << e;
  EXPECT_NE(e.find("semi_implicit_euler or rk4"), std::string::npos) << e;
  const std::string list = error(write("plant:\n  integrator: [rk4]\n"));
  EXPECT_NE(list.find("plant.integrator"), std::string::npos) << list;
}

TEST_F(PlantFile, RefusesUnknownKeysNegativeValuesAndWrongTypesNamingFileAndKey) {
  const auto unknown = write("plant:\n  dt: 0.001\n  stifness: 3\n");
  EXPECT_NE(error(unknown).find("plant.stifness"), std::string::npos) << error(unknown);
  EXPECT_NE(error(unknown).find(unknown), std::string::npos);
  const auto negative = write("plant:\n  sensors: {q_noise: -1}\n");
  EXPECT_NE(error(negative).find("plant.sensors.q_noise"), std::string::npos) << error(negative);
  const auto type = write("plant:\n  motors: maybe\n");
  EXPECT_NE(error(type).find("true or false"), std::string::npos) << error(type);
  const auto dt = write("plant:\n  dt: 0\n");
  EXPECT_NE(error(dt).find("plant.dt"), std::string::npos) << error(dt);
}

TEST_F(PlantFile, MaxCommandAgeIsReadDefaultsTo20MsAndMustBeAFiniteNonNegativeTime) {
  EXPECT_DOUBLE_EQ(load_plant_options(write("plant:\n  dt: 0.001\n"), "plant").max_command_age,
                   0.02);
  const auto f = write("plant:\n  max_command_age: 0.05\n");
  EXPECT_DOUBLE_EQ(load_plant_options(f, "plant").max_command_age, 0.05);
  const auto off = write("plant:\n  max_command_age: 0\n");
  EXPECT_DOUBLE_EQ(load_plant_options(off, "plant").max_command_age, 0.0);
  const auto negative = write("plant:\n  max_command_age: -0.02\n");
  EXPECT_NE(error(negative).find("plant.max_command_age"), std::string::npos) << error(negative);
  const auto inf = write("plant:\n  max_command_age: .inf\n");
  EXPECT_NE(error(inf).find("plant.max_command_age"), std::string::npos) << error(inf);
}

TEST(PlantConstruction, MotorsOnWithoutMotorDataNamesTheJointAndTheFix) {
  auto r = load_shipped("planar_2link");
  r.actuators[1].motor.reset();
  try {
    Plant plant(r, PlantOptions{});
    FAIL();
  } catch (const PlantError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(r.actuators[1].joint), std::string::npos) << what;
    EXPECT_NE(what.find("plant.motors: false"), std::string::npos) << what;
  }
}

TEST(PlantConstruction, BadCommandsThrowAndLeaveThePlantUsable) {
  const auto r = load_shipped("planar_2link");
  PlantOptions o;
  o.motors = false;
  Plant plant(r, o);
  EXPECT_THROW(plant.step(Input{InputMode::kTorque, Eigen::VectorXd::Zero(3)}), PlantError);
  EXPECT_THROW(plant.step(Input{InputMode::kTorque, Eigen::Vector2d(NAN, 0)}), PlantError);
  EXPECT_THROW(plant.step(Input{InputMode::kVoltage, Eigen::Vector2d::Zero()}), PlantError);
  EXPECT_EQ(plant.step_count(), 0);
  plant.step(Input{InputMode::kTorque, Eigen::Vector2d::Zero()});
  EXPECT_EQ(plant.step_count(), 1);
  EXPECT_TRUE(plant.measurement().q.allFinite());
}

}  // namespace
}  // namespace arm::plant
