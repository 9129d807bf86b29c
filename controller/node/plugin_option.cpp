#include "plugin_option.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>

namespace arm::controller {

CLI::Option* add_plugin_option(CLI::App& app, std::vector<std::string>& paths,
                               const std::string& what_its_laws_do) {
  return app
      .add_option("--plugin", paths,
                  fmt::format("control-law plugin to load (a shared library implementing "
                              "arm/controller/plugin.hpp); repeat it for several. {}; a library "
                              "of another plugin interface version, or a law name already taken, "
                              "is refused",
                              what_its_laws_do))
      ->type_name("FILE")
      ->allow_extra_args(false);  // one file per --plugin: `--plugin a.so LAW` leaves LAW alone
}

std::shared_ptr<const Registry> load_plugin_option(const std::vector<std::string>& paths,
                                                   const std::string& tool,
                                                   std::vector<LoadedPlugin>* loaded) {
  try {
    return registry_with_plugins(paths, loaded);
  } catch (const PluginError& e) {
    fmt::print(stderr, "{}: error: --plugin: {}\n", tool, e.what());
    return nullptr;
  }
}

}  // namespace arm::controller
