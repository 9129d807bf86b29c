// A plugin built as if against another plugin interface version (the next one): the host must
// refuse it from its version alone and never call its registration, which aborts here.
#include <cstdlib>

#include "arm/controller/plugin.hpp"

extern "C" ARM_CONTROLLER_PLUGIN_EXPORT int arm_controller_plugin_interface_version() {
  return ARM_CONTROLLER_PLUGIN_INTERFACE_VERSION + 1;
}

extern "C" ARM_CONTROLLER_PLUGIN_EXPORT void arm_controller_plugin_register(
    arm::controller::Registry* /*registry*/) {
  std::abort();  // a host that calls this after the version check failed has a bug
}
