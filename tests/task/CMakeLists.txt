# Objective-function tests (finite differences, navigation functions); included from
# tests/CMakeLists.txt (paths relative to this file).
arm_add_test(task_objectives_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/obstacle_test.cpp
                     ${CMAKE_CURRENT_LIST_DIR}/gradient_test.cpp
                     ${CMAKE_CURRENT_LIST_DIR}/validate_test.cpp
                     ${CMAKE_CURRENT_LIST_DIR}/navigation_test.cpp
             LIBS arm_test_support arm_task)
target_include_directories(task_objectives_test PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../model)
