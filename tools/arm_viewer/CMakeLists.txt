# arm-viewer: the browser's view of a running system or a log. Added from
# tools/CMakeLists.txt.
#   arm_viewer_bridge  messages to the page's JSON, the page's commands to bus requests
#                      (through arm_bus_requests, armctl's), the web server (civetweb), live and
#                      replay bridges; arm-sim links it for --viewer (memq:// is one process)
#   arm-viewer         the command line
# The page (web/) loads three.js and uPlot from node_modules here (tools/setup.sh installs them).
# Not find_package(civetweb): Debian's config file also imports the civetweb server program,
# which libcivetweb-dev does not install, and then fails.
find_library(CIVETWEB_LIBRARY civetweb REQUIRED)
find_path(CIVETWEB_INCLUDE_DIR civetweb.h REQUIRED)
add_library(arm_viewer_bridge STATIC message_json.cpp arm_geometry.cpp page_commands.cpp
            session_info.cpp feed.cpp web_server.cpp live_bridge.cpp log_index.cpp
            replay_bridge.cpp page_files.cpp)
target_include_directories(arm_viewer_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_viewer_bridge PUBLIC arm_bus_requests arm_messages arm_model
                      arm_controller nlohmann_json::nlohmann_json PkgConfig::LCM
                      PRIVATE armlog_lib arm_node_support arm_controller_node arm_planner_io
                      ${CIVETWEB_LIBRARY} fmt::fmt)
target_include_directories(arm_viewer_bridge SYSTEM PRIVATE ${CIVETWEB_INCLUDE_DIR})
target_compile_definitions(arm_viewer_bridge PRIVATE
                           ARM_VIEWER_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web"
                           ARM_VIEWER_MODULES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/node_modules")
add_executable(arm-viewer main.cpp)
target_compile_options(arm-viewer PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(arm-viewer PRIVATE arm_directory_reader arm_viewer_bridge arm_plugin_option arm_message_auth arm_node_support
                      arm_model CLI11::CLI11 fmt::fmt)
