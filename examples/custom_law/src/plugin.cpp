// The plugin's entry point (arm/controller/plugin.hpp): the interface version it was built
// against, and the registration of its one law.
#include "arm/controller/plugin.hpp"

#include "bounded_spring_pd.hpp"

ARM_CONTROLLER_PLUGIN_INTERFACE()

extern "C" ARM_CONTROLLER_PLUGIN_EXPORT void arm_controller_plugin_register(
    arm::controller::Registry* registry) {
  registry->add(custom_law::kBoundedSpringPd, custom_law::make_bounded_spring_pd);
}
