// A plugin that reports its interface version but has no registration function.
#include "arm/controller/plugin.hpp"

ARM_CONTROLLER_PLUGIN_INTERFACE()
