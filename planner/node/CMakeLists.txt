# The arm-planner node. Added from launch/scenario/CMakeLists.txt (binary dir build/planner/node;
# it needs the scenario library, which is built after planner/).
#   arm_planner_core  PlannerCore (requests, plans, objectives, selections, the supervisor) with
#                     no LCM instance, bus messages only as data
#   arm_planner_node  PlannerNode: PlannerCore over an lcm::LCM it is given
#   arm-planner       the command line
set(_pnode ${CMAKE_CURRENT_LIST_DIR})
add_library(arm_planner_core ${_pnode}/planner_core.cpp ${_pnode}/supervisor.cpp)
target_include_directories(arm_planner_core PUBLIC ${_pnode})
target_link_libraries(arm_planner_core PUBLIC arm_planner_io arm_motion arm_controller arm_model arm_messages arm_message_auth
                      arm_node_support PRIVATE fmt::fmt)
add_library(arm_planner_node ${_pnode}/planner_node.cpp)
target_include_directories(arm_planner_node PUBLIC ${_pnode})
target_link_libraries(arm_planner_node PUBLIC arm_planner_core PRIVATE fmt::fmt)
add_executable(arm-planner ${_pnode}/arm_planner_main.cpp)
target_compile_options(arm-planner PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(arm-planner PRIVATE arm_node_support arm_planner_node arm_scenario_nodes CLI11::CLI11 fmt::fmt)
