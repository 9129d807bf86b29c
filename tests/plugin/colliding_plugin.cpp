// A plugin whose law takes a built-in law's name (pd_gravity): the host must refuse it.
#include "arm/controller/plugin.hpp"

ARM_CONTROLLER_PLUGIN_INTERFACE()

extern "C" ARM_CONTROLLER_PLUGIN_EXPORT void arm_controller_plugin_register(
    arm::controller::Registry* registry) {
  registry->add("pd_gravity",
                [] { return arm::controller::default_registry().create("pd_gravity"); });
}
