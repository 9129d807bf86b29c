# armctl: the command line for a running system (status, laws, select, set-point, sim control).
# Added from launch/scenario/CMakeLists.txt (binary dir build/tools/armctl).
# arm_bus_requests: the requests armctl sends, built without a bus; the viewer bridge
# (tools/arm_viewer) sends the same messages through it.
add_library(arm_bus_requests requests.cpp)
target_include_directories(arm_bus_requests PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_bus_requests PUBLIC arm_messages arm_message_auth
                      PRIVATE arm_scenario arm_controller arm_node_support fmt::fmt)
add_executable(armctl armctl.cpp commands.cpp)
target_compile_options(armctl PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(armctl PRIVATE arm_directory_reader arm_bus_requests arm_scenario arm_controller arm_plugin_option arm_planner_io arm_messages arm_message_auth arm_node_support CLI11::CLI11
                      fmt::fmt)
