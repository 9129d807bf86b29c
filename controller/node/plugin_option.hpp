// The `--plugin FILE` option every program that names laws shares (arm-controller, armctl,
// arm-lyapunov, arm-viewer, arm-law-check, armlog replay-controller): one repeatable option with
// one help text, and one message when a plugin cannot be used.
//
//   std::vector<std::string> plugins;
//   arm::controller::add_plugin_option(app, plugins, "Its laws are listed by armctl laws");
//   ...parse...
//   const auto laws = arm::controller::load_plugin_option(plugins, "armctl");
//   if (!laws) return 2;  // "armctl: error: --plugin: plugin 'x.so': no such file" was printed
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "arm/controller/plugin_loader.hpp"
#include "arm/controller/registry.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace arm::controller {

/// Adds the repeatable `--plugin FILE` to `app` (or a subcommand), collecting into `paths`; each
/// `--plugin` takes one file (a positional after it stays a positional). The
/// help says what a plugin is and that it repeats, then `what_its_laws_do` (one sentence, no
/// final period), then that a plugin of another interface version or a taken name is refused.
CLI::Option* add_plugin_option(CLI::App& app, std::vector<std::string>& paths,
                               const std::string& what_its_laws_do);

/// default_registry() plus the laws of the plugins in `paths`, in order (registry_with_plugins);
/// `loaded`, if given, receives what each added. A plugin that cannot be used: prints
/// "<tool>: error: --plugin: <why>" (PluginError's message, which names the file) on stderr and
/// returns null; the tool then exits 2.
std::shared_ptr<const Registry> load_plugin_option(const std::vector<std::string>& paths,
                                                   const std::string& tool,
                                                   std::vector<LoadedPlugin>* loaded = nullptr);

}  // namespace arm::controller
