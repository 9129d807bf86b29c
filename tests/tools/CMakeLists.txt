# Tests of the tools: arm-relay (tools/arm_relay), arm-logger (tools/arm_logger) and
# tools/tidy_groups.py. Included from tests/CMakeLists.txt (include(tools/CMakeLists.txt)); paths
# are given from this file's directory.
set(_tt ${CMAKE_CURRENT_LIST_DIR})
arm_add_test(relay_fault_model_test SOURCES ${_tt}/relay_fault_model_test.cpp LIBS arm_relay_fault_model)
add_executable(relay_probe ${_tt}/relay_probe.cpp)
target_link_libraries(relay_probe PRIVATE arm_messages arm_node_support CLI11::CLI11)
# arm-relay between two udpm:// ports in a network namespace the test creates and always removes.
add_test(NAME arm_relay_netns_test
         COMMAND ${_tt}/arm_relay_netns_test.sh $<TARGET_FILE:arm-relay> $<TARGET_FILE:relay_probe>)
set_tests_properties(arm_relay_netns_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS wallclock)
# arm-relay's command line: one-line errors naming the option, rule or field; exit 2 / 3 (no bus).
add_test(NAME arm_relay_cli COMMAND ${_tt}/arm_relay_cli_test.sh $<TARGET_FILE:arm-relay>)
set_tests_properties(arm_relay_cli PROPERTIES LABELS wallclock)
# tools/tidy_groups.py (lint_clang_tidy's engine) on a tiny project: a planted warning reported at
# its file and line, colliding files split, clean files passed.
add_test(NAME tidy_groups_reports_planted_warning_and_splits_collisions
         COMMAND ${_tt}/tidy_groups_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(tidy_groups_reports_planted_warning_and_splits_collisions
                     PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
# arm-logger (tools/arm_logger): its BusLog in-process over memq://, and the program on a real bus
# in a network namespace the test creates and always removes.
arm_add_test(bus_log_test SOURCES ${_tt}/bus_log_test.cpp LIBS arm_bus_log arm_log_reader)
add_test(NAME arm_logger_netns_test
         COMMAND ${_tt}/arm_logger_netns_test.sh $<TARGET_FILE:arm-logger> $<TARGET_FILE:relay_probe>)
set_tests_properties(arm_logger_netns_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS wallclock)

# tools/lcm-spy under Xvfb against arm-plant in a namespace (needs root, Xvfb, a JDK and the
# build's arm_msgs.jar; skips otherwise). Screenshots go to <build>/tests/tools/artefacts.
if(TARGET arm_messages_java)
  add_test(NAME lcm_spy_decodes_arm_state_netns_test
           COMMAND ${_tt}/lcm_spy_netns_test.sh $<TARGET_FILE:arm-plant>
                   ${CMAKE_BINARY_DIR}/java/arm_msgs.jar ${CMAKE_BINARY_DIR}/tests/tools/artefacts)
  set_tests_properties(lcm_spy_decodes_arm_state_netns_test PROPERTIES SKIP_RETURN_CODE 77
                       TIMEOUT 180 LABELS wallclock)
else()
  add_test(NAME lcm_spy_decodes_arm_state_netns_test
           COMMAND sh -c "echo 'skip: no JDK or liblcm-java at configure time'; exit 77")
  set_tests_properties(lcm_spy_decodes_arm_state_netns_test PROPERTIES SKIP_RETURN_CODE 77)
endif()

# bench/merge_results.py: a benchmark run of some groups keeps the other groups' latest figures.
add_test(NAME bench_results_merge_keeps_other_groups
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/bench/merge_results_test.py
                 ${PROJECT_SOURCE_DIR})

# Dependencies point one way (tools/check_dependencies.py: its parts, their order and the uses
# that still break it, each with its reason); the second test checks the checker on a copy.
add_test(NAME lint_dependency_direction
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_dependencies.py
                 ${PROJECT_SOURCE_DIR})
add_test(NAME check_dependencies_reports_upward_includes_and_stale_exceptions
         COMMAND ${_tt}/check_dependencies_test.sh ${PROJECT_SOURCE_DIR})
