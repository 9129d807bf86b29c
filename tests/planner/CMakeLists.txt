# Planner tests: motion planning, the planner's node and core.
foreach(part motion)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/${part}/CMakeLists.txt)
    include(${CMAKE_CURRENT_LIST_DIR}/${part}/CMakeLists.txt)
  endif()
endforeach()
arm_add_test(planner_node_memq_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/planner_node_memq_test.cpp
             LIBS arm_planner_node arm_controller_node arm_plant_node arm_model)
target_include_directories(planner_node_memq_test PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../controller_node)
# The node's decisions without a bus (PlannerCore and a recording publisher).
arm_add_test(planner_core_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/planner_core_test.cpp
             LIBS arm_planner_core arm_model)
target_include_directories(planner_core_test PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../controller_node)
arm_add_test(planner_config_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/planner_config_test.cpp
             LIBS arm_planner_config arm_model)
arm_add_test(planner_supervisor_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/supervisor_test.cpp
             LIBS arm_planner_node arm_model)
# A 20,000-knot Panda trajectory (3.6 MB) round-trips and is accepted.
arm_add_test(large_trajectory_memq_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/large_trajectory_memq_test.cpp
             LIBS arm_planner_node arm_controller_node arm_plant_node arm_model)
target_include_directories(large_trajectory_memq_test PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../controller_node)
