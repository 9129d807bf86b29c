// Loading control-law plugins (plugin.hpp) into a registry: arm-controller --plugin and
// arm-law-check use it. dlopen is the only system call; no bus, no plant.
//
//   std::shared_ptr<const Registry> r = registry_with_plugins({"./libmylaw.so"});  // or throws
//   LawSwitch sw(*r, context, 10.0);                     // built-in and plugin laws alike
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "arm/controller/registry.hpp"

namespace arm::controller {

/// A plugin that cannot be used: the message names the file and what is wrong (no such file,
/// not a loadable library, a missing symbol, another interface version, a name collision, a
/// registration that threw, a factory that makes a law of another name).
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LoadedPlugin {
  std::string path;               ///< as given
  int interface_version = 0;      ///< what the library reported
  std::vector<std::string> laws;  ///< the names it added, sorted
};

/// Opens the library at `path` (a file path, relative to the working directory or absolute; no
/// search of LD_LIBRARY_PATH), checks its interface version against kPluginInterfaceVersion and
/// adds its laws to `registry`. Throws PluginError; on a throw `registry` is unchanged.
LoadedPlugin load_plugin(const std::string& path, Registry& registry);

/// default_registry() plus the laws of every plugin in `paths`, in order (a later plugin may not
/// reuse an earlier one's name either). `loaded`, if given, receives what each plugin added.
std::shared_ptr<const Registry> registry_with_plugins(const std::vector<std::string>& paths,
                                                      std::vector<LoadedPlugin>* loaded = nullptr);

}  // namespace arm::controller
