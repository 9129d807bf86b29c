#include "page_files.hpp"

#include <filesystem>

#include "arm/model/loaders.hpp"

namespace arm::viewer {

WebServerOptions page_server_options(int port, const std::string& web_root,
                                     const std::string& modules_dir) {
  WebServerOptions o;
  o.port = port;
  // An installed copy serves the page from <prefix>/share/lyapunov-arm/viewer; the build tree
  // from the source tree.
  const auto share = model::installed_share_dir();
  const std::filesystem::path default_web =
      share ? *share / "viewer" / "web" : std::filesystem::path(ARM_VIEWER_WEB_DIR);
  const std::filesystem::path default_modules =
      share ? *share / "viewer" / "node_modules" : std::filesystem::path(ARM_VIEWER_MODULES_DIR);
  o.web_root = web_root.empty() ? default_web.string() : web_root;
  const std::filesystem::path modules =
      modules_dir.empty() ? default_modules : std::filesystem::path(modules_dir);
  o.libraries["/lib/three/"] = modules / "three";
  o.libraries["/lib/uplot/"] = modules / "uplot" / "dist";
  return o;
}

}  // namespace arm::viewer
