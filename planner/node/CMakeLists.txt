# The arm-planner node. Added from launch/scenario/CMakeLists.txt (binary dir build/planner/node),
# after the controller's libraries it links (arm_controller_yaml).
#   arm_planner_config  PlannerConfig, its checks and its YAML reader (the scenario's planner:
#                     section): no LCM
#   arm_planner_core  PlannerCore (requests, plans, objectives, selections, the supervisor) with
#                     no LCM instance, bus messages only as data
#   arm_planner_node  PlannerNode: PlannerCore over an lcm::LCM it is given
#   arm_planner_scenario  the planner's part of a scenario file (planner_scenario.hpp), for
#                     arm-planner --scenario
#   arm-planner       the command line
set(_pnode ${CMAKE_CURRENT_LIST_DIR})
add_library(arm_planner_config ${_pnode}/planner_config.cpp)
target_include_directories(arm_planner_config PUBLIC ${_pnode})
target_link_libraries(arm_planner_config PUBLIC arm_controller arm_model arm_motion
                      PRIVATE arm_controller_yaml fmt::fmt)
add_library(arm_planner_core ${_pnode}/planner_core.cpp ${_pnode}/supervisor.cpp)
target_include_directories(arm_planner_core PUBLIC ${_pnode})
target_link_libraries(arm_planner_core PUBLIC arm_planner_config arm_planner_io arm_motion arm_controller arm_model arm_messages arm_message_auth
                      arm_node_support PRIVATE fmt::fmt)
add_library(arm_planner_node ${_pnode}/planner_node.cpp)
target_include_directories(arm_planner_node PUBLIC ${_pnode})
target_link_libraries(arm_planner_node PUBLIC arm_planner_core PRIVATE fmt::fmt)
add_library(arm_planner_scenario ${_pnode}/planner_scenario.cpp)
target_include_directories(arm_planner_scenario PUBLIC ${_pnode})
target_link_libraries(arm_planner_scenario PUBLIC arm_planner_core arm_config
                      PRIVATE arm_controller_yaml arm_planner_io)
add_executable(arm-planner ${_pnode}/arm_planner_main.cpp)
target_compile_options(arm-planner PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(arm-planner PRIVATE arm_node_support arm_planner_node arm_planner_scenario arm_plant
                      CLI11::CLI11 fmt::fmt)
