# armctl: the command line for a running system (status, laws, select, set-point, sim control).
# Added from launch/scenario/CMakeLists.txt (binary dir build/tools/armctl).
add_executable(armctl armctl.cpp)
target_link_libraries(armctl PRIVATE arm_scenario arm_controller arm_planner_io arm_messages arm_message_auth arm_node_support CLI11::CLI11
                      fmt::fmt)
