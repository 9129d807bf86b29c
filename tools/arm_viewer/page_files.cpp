#include "page_files.hpp"

namespace arm::viewer {

WebServerOptions page_server_options(int port, const std::string& web_root,
                                     const std::string& modules_dir) {
  WebServerOptions o;
  o.port = port;
  o.web_root = web_root.empty() ? std::string(ARM_VIEWER_WEB_DIR) : web_root;
  const std::filesystem::path modules =
      modules_dir.empty() ? std::string(ARM_VIEWER_MODULES_DIR) : modules_dir;
  o.libraries["/lib/three/"] = modules / "three";
  o.libraries["/lib/uplot/"] = modules / "uplot" / "dist";
  return o;
}

}  // namespace arm::viewer
