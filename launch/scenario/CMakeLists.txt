# Scenario files (arm_scenario: pure, no bus), and the programs built on them. Added from the
# top-level CMakeLists.txt with add_subdirectory(launch/scenario).
#   arm_scenario   load_scenario(): validates a scenario YAML; errors name file, key and reason
#   arm-sim        plant and controller nodes in one process over memq://, logging the bus
#   arm-scenario   check a scenario (--json for the launcher) and report a run from its log
#   armctl         the command line for a running system (tools/armctl)
add_library(arm_scenario src/scenario.cpp src/scenario_sections.cpp)
target_include_directories(arm_scenario PUBLIC include)
target_link_libraries(arm_scenario PUBLIC arm_config arm_controller arm_controller_config
                      arm_controller_yaml arm_planner_config arm_plant arm_plant_scenario arm_model
                      PRIVATE arm_planner_io arm_motion yaml-cpp fmt::fmt)

add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../sim ${CMAKE_BINARY_DIR}/launch/sim)
add_subdirectory(${PROJECT_SOURCE_DIR}/tools/armctl ${CMAKE_BINARY_DIR}/tools/armctl)

add_subdirectory(${PROJECT_SOURCE_DIR}/planner/node ${CMAKE_BINARY_DIR}/planner/node)
