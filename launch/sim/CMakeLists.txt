# Programs built on the scenario library. Added from launch/scenario/CMakeLists.txt.
#   arm_scenario_nodes  a scenario as the nodes' options (arm-plant, arm-controller, arm-sim)
#                       and the fleet: N arms of a scenario on one bus in one thread (--arms)
#   arm_run_report      a run read back from its LCM log, and the scenario's expect: checks
#   arm-sim             plant + controller in one process over memq://, writing the log itself
#                       (--viewer: the browser viewer's bridge in the same process)
#   arm-scenario        check scenario files; report a run from its log
add_library(arm_scenario_nodes scenario_nodes.cpp fleet.cpp)
target_include_directories(arm_scenario_nodes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_scenario_nodes PUBLIC arm_scenario arm_controller_node arm_plant_node
                      arm_planner_node PRIVATE fmt::fmt)

add_library(arm_run_report run_report.cpp)
target_include_directories(arm_run_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_run_report PUBLIC arm_scenario PRIVATE arm_log_reader arm_messages fmt::fmt)

add_executable(arm-sim arm_sim_main.cpp)
target_link_libraries(arm-sim PRIVATE arm_node_support arm_scenario_nodes arm_viewer_bridge arm_bus_log CLI11::CLI11 fmt::fmt
                      PkgConfig::LCM)

add_executable(arm-scenario arm_scenario_main.cpp)
target_link_libraries(arm-scenario PRIVATE arm_node_support arm_run_report CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json)
