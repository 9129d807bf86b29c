// The command-line conventions every tool of the project keeps: `--version`, `--help`, and a
// usage error that names what is wrong on one line and exits 2.
#pragma once

#include <optional>
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace arm::messages {

/// The project's version (CMake's project version), e.g. "0.1.0".
std::string project_version();

/// Adds `--version` to `app` and parses argv. Returns nullopt when the tool should go on, else
/// the exit code: 0 after --help or --version (printed on stdout), 2 after a usage error, which
/// is printed on stderr as "<tool>: error: <what> (<tool> --help shows the options)". An
/// unknown argument is named even when CLI11 would first report a missing required one.
std::optional<int> parse_command_line(CLI::App& app, const std::string& tool, int argc,
                                      const char* const* argv);

}  // namespace arm::messages
