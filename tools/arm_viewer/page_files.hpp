// Where the page's files are: the static page (tools/arm_viewer/web) and the libraries it loads
// from node_modules (three.js, uPlot; installed by tools/setup.sh, outside git).
#pragma once

#include <string>

#include "web_server.hpp"

namespace arm::viewer {

/// Server options for port with the page's files; empty paths take the source tree's.
WebServerOptions page_server_options(int port, const std::string& web_root = "",
                                     const std::string& modules_dir = "");

}  // namespace arm::viewer
