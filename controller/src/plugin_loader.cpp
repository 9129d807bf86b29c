#include "arm/controller/plugin_loader.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <filesystem>
#include <system_error>

#include "arm/controller/plugin.hpp"

namespace arm::controller {
namespace {

std::string last_dl_error() {
  const char* e = dlerror();
  return e != nullptr ? e : "unknown error";
}

}  // namespace

LoadedPlugin load_plugin(const std::string& path, Registry& registry) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty()) throw PluginError("plugin: an empty path (give the library's file)");
  if (!fs::exists(path, ec)) {
    throw PluginError(fmt::format("plugin '{}': no such file", path));
  }
  if (!fs::is_regular_file(path, ec)) {
    throw PluginError(fmt::format("plugin '{}': not a regular file", path));
  }
  // An absolute path: dlopen then opens this file, never one it finds on its search path.
  const std::string file = fs::absolute(path, ec).string();
  dlerror();
  // RTLD_LOCAL: the plugin's own copies of the libraries it links stay its own. Never closed:
  // the laws it makes run its code for as long as the process holds them.
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    throw PluginError(fmt::format("plugin '{}': cannot be loaded as a shared library: {}", path,
                                  last_dl_error()));
  }
  dlerror();
  void* version_symbol = dlsym(handle, kPluginVersionSymbol);
  if (version_symbol == nullptr) {
    throw PluginError(
        fmt::format("plugin '{}': no symbol {} (not a control-law plugin, or built without "
                    "ARM_CONTROLLER_PLUGIN_INTERFACE() of arm/controller/plugin.hpp)",
                    path, kPluginVersionSymbol));
  }
  const auto version_of = reinterpret_cast<PluginVersionFunction>(version_symbol);
  LoadedPlugin out;
  out.path = path;
  out.interface_version = version_of();
  if (out.interface_version != kPluginInterfaceVersion) {
    throw PluginError(fmt::format(
        "plugin '{}' was built against plugin interface version {}, but this program has "
        "version {}; rebuild the plugin against this installation",
        path, out.interface_version, kPluginInterfaceVersion));
  }
  void* register_symbol = dlsym(handle, kPluginRegisterSymbol);
  if (register_symbol == nullptr) {
    throw PluginError(fmt::format(
        "plugin '{}': no symbol {} (the plugin must define extern \"C\" void {}(Registry*))", path,
        kPluginRegisterSymbol, kPluginRegisterSymbol));
  }
  const auto register_laws = reinterpret_cast<PluginRegisterFunction>(register_symbol);
  auto own = std::make_shared<Registry>();
  try {
    register_laws(own.get());
  } catch (const std::exception& e) {
    throw PluginError(fmt::format("plugin '{}': its registration failed: {}", path, e.what()));
  }
  out.laws = own->names();
  if (out.laws.empty()) throw PluginError(fmt::format("plugin '{}' registered no law", path));
  for (const auto& name : out.laws) {
    if (registry.contains(name)) {
      throw PluginError(fmt::format(
          "plugin '{}': law '{}' is already registered (a built-in law or an earlier plugin's); "
          "give the plugin's law another name",
          path, name));
    }
    std::unique_ptr<ControlLaw> probe;
    try {
      probe = own->create(name);
    } catch (const std::exception& e) {
      throw PluginError(
          fmt::format("plugin '{}': law '{}' cannot be made: {}", path, name, e.what()));
    }
    if (!probe) throw PluginError(fmt::format("plugin '{}': law '{}' makes no law", path, name));
    if (probe->name() != name) {
      throw PluginError(fmt::format(
          "plugin '{}': law registered as '{}' calls itself '{}' (name() must be the registered "
          "name)",
          path, name, probe->name()));
    }
  }
  for (const auto& name : out.laws) {
    registry.add(name, [own, name] { return own->create(name); });
  }
  return out;
}

std::shared_ptr<const Registry> registry_with_plugins(const std::vector<std::string>& paths,
                                                      std::vector<LoadedPlugin>* loaded) {
  auto registry = std::make_shared<Registry>(default_registry());
  for (const auto& path : paths) {
    LoadedPlugin p = load_plugin(path, *registry);
    if (loaded != nullptr) loaded->push_back(std::move(p));
  }
  return registry;
}

}  // namespace arm::controller
