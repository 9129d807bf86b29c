// The entry point of a control-law plugin: a shared library that arm-controller (--plugin),
// arm-law-check and the plugin loader (plugin_loader.hpp) open at run time and that adds laws to
// their registry, so that a new law needs no fork of this project.
//
// A plugin implements the two functions below with C linkage, built against the installed
// package (find_package(lyapunov_arm), target lyapunov_arm::arm_controller):
//
//   #include "arm/controller/plugin.hpp"
//   ARM_CONTROLLER_PLUGIN_INTERFACE()   // defines arm_controller_plugin_interface_version()
//   extern "C" ARM_CONTROLLER_PLUGIN_EXPORT void arm_controller_plugin_register(
//       arm::controller::Registry* registry) {
//     registry->add("my_law", [] { return std::make_unique<MyLaw>(); });
//   }
//
// The host reads the interface version first and refuses a library built against another one
// (its Registry or ControlLaw may be laid out differently) without calling anything else in it.
// It then calls the registration function with an empty registry of the plugin's own and adds
// what it registered to its own registry, refusing a name that is already taken (a built-in law
// or an earlier plugin's). A registered name must equal the name() of the law its factory makes.
// A loaded library stays loaded for the life of the process (its laws' code lives in it).
//
// Build the plugin with the same compiler and the same installed version of this package as the
// host: the interface is C++ (the Registry and ControlLaw classes), not a C ABI. The version
// constant changes whenever control_law.hpp, registry.hpp or this header change in a way that
// breaks a built plugin.
#pragma once

#include "arm/controller/registry.hpp"

/// The plugin interface this header describes (a plain macro so that the plugin's definition of
/// arm_controller_plugin_interface_version() records the value it was compiled with).
#define ARM_CONTROLLER_PLUGIN_INTERFACE_VERSION 1

/// Makes a function visible to dlsym also when the plugin is compiled with -fvisibility=hidden.
#define ARM_CONTROLLER_PLUGIN_EXPORT __attribute__((visibility("default")))

/// Defines arm_controller_plugin_interface_version() to return the version of this header.
#define ARM_CONTROLLER_PLUGIN_INTERFACE()                                                 \
  extern "C" ARM_CONTROLLER_PLUGIN_EXPORT int arm_controller_plugin_interface_version() { \
    return ARM_CONTROLLER_PLUGIN_INTERFACE_VERSION;                                       \
  }

// What a plugin defines (declared here so that a definition of another signature fails to
// compile; the host finds them with dlsym, never by linking).
extern "C" {
/// Returns the ARM_CONTROLLER_PLUGIN_INTERFACE_VERSION the plugin was compiled with (define it
/// with ARM_CONTROLLER_PLUGIN_INTERFACE()).
ARM_CONTROLLER_PLUGIN_EXPORT int arm_controller_plugin_interface_version();
/// Adds the plugin's laws to `registry` (an empty registry of the plugin's own; the host merges
/// it into its own after checking every name).
ARM_CONTROLLER_PLUGIN_EXPORT void arm_controller_plugin_register(
    arm::controller::Registry* registry);
}

namespace arm::controller {

inline constexpr int kPluginInterfaceVersion = ARM_CONTROLLER_PLUGIN_INTERFACE_VERSION;
/// The symbols the host looks up with dlsym.
inline constexpr const char* kPluginVersionSymbol = "arm_controller_plugin_interface_version";
inline constexpr const char* kPluginRegisterSymbol = "arm_controller_plugin_register";

/// arm_controller_plugin_interface_version(): the interface version the plugin was built against.
using PluginVersionFunction = int (*)();
/// arm_controller_plugin_register(registry): adds the plugin's laws (Registry::add; it may throw
/// ControlError, which the host reports naming the library).
using PluginRegisterFunction = void (*)(Registry* registry);

}  // namespace arm::controller
