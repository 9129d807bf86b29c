# Objective-function tests; included from tests/planner/CMakeLists.txt (paths relative to this file).
arm_add_test(planner_objectives_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/obstacle_test.cpp
                     ${CMAKE_CURRENT_LIST_DIR}/gradient_test.cpp
                     ${CMAKE_CURRENT_LIST_DIR}/validate_test.cpp
                     ${CMAKE_CURRENT_LIST_DIR}/navigation_test.cpp
             LIBS arm_test_support arm_objectives)
target_include_directories(planner_objectives_test PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../../model)
