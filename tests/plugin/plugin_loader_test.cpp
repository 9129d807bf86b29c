// The plugin loader (plugin_loader.hpp) on examples/custom_law's plugin and on deliberately
// broken ones: each refusal names the file and what is wrong and leaves the registry as it was;
// the good plugin's law is created from the extended registry and steps the planar 2-link arm.
#include "arm/controller/plugin_loader.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "arm/controller/certificate_guard.hpp"
#include "arm/controller/conformance.hpp"
#include "arm/controller/plugin.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/plant.hpp"

namespace arm::controller {
namespace {

// The message of the PluginError that loading `path` into a copy of the built-in registry
// throws, checking that the registry is unchanged; "" if it loaded.
std::string refusal_of(const std::string& path) {
  Registry registry = default_registry();
  try {
    (void)load_plugin(path, registry);
  } catch (const PluginError& e) {
    EXPECT_EQ(registry.names(), default_registry().names()) << "a refusal changed the registry";
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(PluginLoader, PluginOfAnotherInterfaceVersionIsRefusedNamingFileAndBothVersions) {
  const std::string why = refusal_of(ARM_WRONG_VERSION_PLUGIN);
  // (its registration function aborts: reaching this line shows it was never called)
  EXPECT_TRUE(contains(why, ARM_WRONG_VERSION_PLUGIN)) << why;
  EXPECT_TRUE(contains(why, "version " + std::to_string(kPluginInterfaceVersion + 1))) << why;
  EXPECT_TRUE(contains(why, "version " + std::to_string(kPluginInterfaceVersion))) << why;
}

TEST(PluginLoader, PluginWithoutRegistrationFunctionIsRefusedNamingTheSymbol) {
  const std::string why = refusal_of(ARM_NO_REGISTER_PLUGIN);
  EXPECT_TRUE(contains(why, ARM_NO_REGISTER_PLUGIN)) << why;
  EXPECT_TRUE(contains(why, "no symbol arm_controller_plugin_register")) << why;
}

TEST(PluginLoader, LibraryWithoutPluginSymbolsIsRefusedNamingTheVersionSymbol) {
  const std::string why = refusal_of(ARM_NOT_A_PLUGIN);
  EXPECT_TRUE(contains(why, "no symbol arm_controller_plugin_interface_version")) << why;
}

TEST(PluginLoader, MissingFileAndNonLibraryAreRefusedNamingTheFile) {
  const std::string missing = "no/such/libplugin.so";
  EXPECT_TRUE(contains(refusal_of(missing), "'" + missing + "': no such file"))
      << refusal_of(missing);
  // A file that is not a shared library (text named like one).
  const auto text = std::filesystem::temp_directory_path() /
                    ("not_a_library_" + std::to_string(getpid()) + ".so");
  std::ofstream(text) << "not a shared library\n";
  const std::string why = refusal_of(text.string());
  std::filesystem::remove(text);
  EXPECT_TRUE(contains(why, "cannot be loaded as a shared library")) << why;
}

TEST(PluginLoader, LawNamedLikeABuiltInLawIsRefused) {
  const std::string why = refusal_of(ARM_COLLIDING_PLUGIN);
  EXPECT_TRUE(contains(why, ARM_COLLIDING_PLUGIN)) << why;
  EXPECT_TRUE(contains(why, "law 'pd_gravity' is already registered")) << why;
}

TEST(PluginLoader, SamePluginTwiceIsRefusedAsACollisionWithTheFirst) {
  try {
    (void)registry_with_plugins({ARM_CUSTOM_LAW_PLUGIN, ARM_CUSTOM_LAW_PLUGIN});
    FAIL() << "the second copy of bounded_spring_pd was accepted";
  } catch (const PluginError& e) {
    EXPECT_TRUE(contains(e.what(), "law 'bounded_spring_pd' is already registered")) << e.what();
  }
}

// The good plugin: its law joins the built-in ones and steps the 2-link arm (gravity, coupled
// M(q)) to its set point, certified on every report, V never rising. Tolerances: the slow mode
// decays at ~4/s (gains as in examples/custom_law's own test), so after 4 s the error is below
// 1e-3 of the start's by a wide margin; V rises by at most 1e-6 V(0) (rounding: the damped,
// semi-implicitly stepped plant loses V every step, as the conformance suite measures for the
// built-in PD laws).
TEST(PluginLoader, GoodPluginLawIsCreatedAndStepped) {
  std::vector<LoadedPlugin> loaded;
  const auto registry = registry_with_plugins({ARM_CUSTOM_LAW_PLUGIN}, &loaded);
  ASSERT_EQ(loaded.size(), 1U);
  EXPECT_EQ(loaded[0].interface_version, kPluginInterfaceVersion);
  EXPECT_EQ(loaded[0].laws, std::vector<std::string>{"bounded_spring_pd"});
  EXPECT_EQ(registry->names().size(), default_registry().names().size() + 1);
  EXPECT_TRUE(registry->contains("pd_gravity"));

  const model::RobotDescription robot =
      model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
  plant::PlantOptions options;
  options.motors = false;
  options.friction = false;
  options.saturation = false;
  options.joint_limits = false;
  plant::Plant plant(robot, options);
  plant.set_state(Eigen::Vector2d(0.3, -0.4), Eigen::Vector2d(0.5, 0.5));
  const auto law = registry->create("bounded_spring_pd");
  ASSERT_EQ(law->name(), "bounded_spring_pd");
  ControlContext context;
  context.model = robot.model;
  context.robot_model = robot.model;
  context.dt = options.dt;
  const ConfigureResult r =
      law->configure(context, {{"kp", {20.0, 10.0}}, {"kd", {3.0, 0.5}}, {"width", {0.3}}});
  ASSERT_TRUE(r.ok) << r.reason;
  // Its parameters are checked like a built-in law's.
  EXPECT_FALSE(law->configure(context, {{"width", {-1.0}}}).ok);
  const Eigen::Vector2d goal(0.8, 0.2);
  const Reference ref{goal, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), {}, {}};
  const double e0 = (plant.measurement().q - goal).cwiseAbs().maxCoeff();
  double v0 = 0.0, lowest = 0.0, rise = 0.0;
  for (int k = 0; k <= 4000; ++k) {
    const plant::Measurement& y = plant.measurement();
    const JointState s{plant.time(), y.q, y.qd};
    if (k == 0) law->activate(s, ref);
    const Eigen::VectorXd tau = law->compute(s, ref);
    ASSERT_TRUE(tau.allFinite());
    const LyapunovReport v = law->lyapunov(s, ref);
    ASSERT_TRUE(v.certified) << v.reason;
    if (k == 0) v0 = lowest = v.value;
    lowest = std::min(lowest, v.value);
    rise = std::max(rise, v.value - lowest);
    plant.step({plant::InputMode::kTorque, tau});
  }
  const double e = (plant.measurement().q - goal).cwiseAbs().maxCoeff();
  std::cout << "bounded_spring_pd: error " << e0 << " -> " << e << " rad, V(0) = " << v0
            << " J, largest rise " << rise << " J\n";
  EXPECT_LT(e, 1e-3 * e0);
  EXPECT_LE(rise, 1e-6 * v0);
}

// The plugin's law passes the conformance checks every built-in law passes (conformance.hpp
// states each check's tolerance and why).
TEST(PluginLoader, GoodPluginLawPassesEveryConformanceCheck) {
  const auto registry = registry_with_plugins({ARM_CUSTOM_LAW_PLUGIN});
  const LawConformance c = check_law(*registry, "bounded_spring_pd",
                                     {{std::filesystem::path(ARM_SHARE_DIR) / "robots"}});
  ASSERT_EQ(c.checks.size(), conformance_checks().size());
  for (const CheckResult& r : c.checks) {
    std::string why;
    for (const auto& f : r.failures) why += "\n  " + f;
    EXPECT_TRUE(r.passed) << r.check << ":" << why;
  }
  EXPECT_EQ(c.certificate.robot, "planar_2link");
  ASSERT_TRUE(c.certificate.certified_from.has_value());
  EXPECT_EQ(*c.certificate.certified_from, 0.0);
}

// A plugin's set-point law can be the certificate guard's law: accepted against the registry
// with the plugin (it follows the joint set point), refused against the built-in registry naming
// the unknown law, as arm-controller --guard and controller.guard.law check it.
TEST(PluginLoader, PluginLawCanBeTheCertificateGuardsLaw) {
  const auto registry = registry_with_plugins({ARM_CUSTOM_LAW_PLUGIN});
  const model::RobotDescription robot =
      model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
  ControlContext context;
  context.model = robot.model;
  context.robot_model = robot.model;
  context.dt = 0.001;
  CertificateGuardOptions guard;
  guard.law = "bounded_spring_pd";
  guard.gains = {{"kp", {20.0, 10.0}}, {"kd", {3.0, 0.5}}, {"width", {0.3}}};
  EXPECT_FALSE(certificate_guard_problem(guard, context, "--guard", *registry).has_value());
  const auto built_in = certificate_guard_problem(guard, context, "--guard");
  ASSERT_TRUE(built_in.has_value());
  EXPECT_TRUE(contains(*built_in, "unknown guard law 'bounded_spring_pd'")) << *built_in;
  guard.gains["width"] = {-1.0};  // its own parameter check still applies
  const auto refused = certificate_guard_problem(guard, context, "--guard", *registry);
  ASSERT_TRUE(refused.has_value());
  EXPECT_TRUE(contains(*refused, "guard law 'bounded_spring_pd' refuses its gains")) << *refused;
}

}  // namespace
}  // namespace arm::controller
