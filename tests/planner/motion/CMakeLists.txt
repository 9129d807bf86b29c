# Motion-planning tests (planner/motion); included from tests/planner/CMakeLists.txt.
set(motion_test_dir ${CMAKE_CURRENT_LIST_DIR})
arm_add_test(motion_collision_checker_test
             SOURCES ${motion_test_dir}/collision_checker_test.cpp
             LIBS arm_test_support arm_motion)
arm_add_test(motion_time_parameterization_test
             SOURCES ${motion_test_dir}/time_parameterization_test.cpp LIBS arm_motion arm_controller)
arm_add_test(motion_planner_test
             SOURCES ${motion_test_dir}/motion_planner_test.cpp
             LIBS arm_test_support arm_motion arm_controller)
# The meshed arm (tests/support/mesh_arm.hpp) in collision checking, planning and closed loop.
arm_add_test(motion_mesh_arm_test
             SOURCES ${motion_test_dir}/mesh_arm_test.cpp
             LIBS arm_test_closed_loop arm_motion arm_bullet_shape arm_controller)
foreach(t motion_collision_checker_test motion_planner_test motion_mesh_arm_test)
  target_include_directories(${t} PRIVATE ${motion_test_dir}/../../model ${motion_test_dir})
endforeach()
