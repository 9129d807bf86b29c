#include "arm/messages/command_line.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <vector>

namespace arm::messages {

std::string project_version() { return ARM_PROJECT_VERSION; }

std::optional<int> parse_command_line(CLI::App& app, const std::string& tool, int argc,
                                      const char* const* argv) {
  app.set_version_flag("--version", tool + " " + project_version() + " (lyapunov-arm)",
                       "print the version and exit");
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // CLI11 checks required arguments before it complains about extra ones; the arguments it
    // could not place are known by then, and an unknown flag is the likelier mistake.
    std::vector<std::string> unplaced = app.remaining(true);
    const std::string what =
        unplaced.empty() || dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr
            ? std::string(e.what())
            : fmt::format("unknown argument{} {}", unplaced.size() > 1 ? "s" : "",
                          fmt::join(unplaced, " "));
    fmt::print(stderr, "{}: error: {} ({} --help shows the options)\n", tool, what, tool);
    return 2;
  }
}

}  // namespace arm::messages
