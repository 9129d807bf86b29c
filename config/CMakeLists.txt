# The scenario file's common part (arm_config: open_scenario_file, scenario_file.hpp): the
# document, the robot, prefix, clock, duration and the events' times and kinds. Every node's
# --scenario and launch/scenario's load_scenario read a file through it. Pure, no bus.
add_library(arm_config src/scenario_file.cpp)
target_include_directories(arm_config PUBLIC include)
target_link_libraries(arm_config PUBLIC arm_model yaml-cpp fmt::fmt)
