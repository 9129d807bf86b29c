include(GoogleTest)
# Every program and helper library of the tests: see ARM_COLD_CODE_OPTIONS.
add_compile_options(${ARM_COLD_CODE_OPTIONS})
find_package(orocos_kdl REQUIRED)

# arm_add_test(<name> SOURCES ... LIBS ... [LABELS ...]): one GoogleTest executable registered
# with ctest; LABELS go to each of its tests.
#
# Label wallclock: every test that runs on the wall clock (realtime nodes, network namespaces,
# arm-relay, the browser) carries it, so that `ctest -L wallclock` runs exactly them
# (tools/test_busy.sh runs them beside a CPU hog; docs/testing.md). A new such test gets it too:
# LABELS wallclock here, or set_property(TEST <name> APPEND PROPERTY LABELS wallclock).
function(arm_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  if(ARG_LABELS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# Helpers many tests share, compiled once (they were compiled into each test that used them:
# 25 and 10 times): the shipped robots and random configurations (model/test_support), and the
# in-process closed loop of law and plant (controller/closed_loop).
add_library(arm_test_support STATIC model/test_support.cpp)
target_link_libraries(arm_test_support PUBLIC arm_model GTest::gtest)
target_compile_definitions(arm_test_support PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")
add_library(arm_test_closed_loop STATIC controller/closed_loop.cpp)
target_link_libraries(arm_test_closed_loop PUBLIC arm_test_support arm_law_conformance arm_controller arm_plant)

arm_add_test(model_dynamics_test SOURCES model/dynamics_test.cpp LIBS arm_test_support arm_model)
arm_add_test(model_kinematics_test SOURCES model/kinematics_test.cpp LIBS arm_test_support arm_model)
arm_add_test(model_parameters_test SOURCES model/parameters_test.cpp LIBS arm_test_support arm_model)
arm_add_test(model_loaders_test SOURCES model/loaders_test.cpp LIBS arm_test_support arm_model yaml-cpp)
arm_add_test(model_mesh_test SOURCES model/mesh_test.cpp LIBS arm_model)
arm_add_test(model_kdl_reference_test SOURCES model/kdl_reference_test.cpp
             LIBS arm_test_support arm_model orocos-kdl)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME messages_every_field_has_unit_and_header
         COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/tools/lint_messages.py
                 ${CMAKE_SOURCE_DIR}/messages)
# The label wallclock on every script test that uses namespaces, the relay, the launcher,
# realtime nodes or the browser (tools/check_wallclock_labels.py; docs/testing.md).
add_test(NAME every_wall_clock_script_test_has_the_wallclock_label
         COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/tools/check_wallclock_labels.py
                 ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
add_test(NAME reap_stale_netns_removes_only_namespaces_of_dead_owners
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/reap_stale_netns_test.sh)
set_tests_properties(reap_stale_netns_removes_only_namespaces_of_dead_owners PROPERTIES
                     SKIP_RETURN_CODE 77 LABELS wallclock)
# docs/cli/ is each tool's --help (tools/gen_cli_docs.py); every tool answers --version and
# exits 2 on a bad option.
add_test(NAME cli_docs_match_every_tools_help_and_tools_keep_the_conventions
         COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/tools/gen_cli_docs.py
                 --build ${CMAKE_BINARY_DIR} --check)
add_test(NAME arm_model_tool_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/arm_model_cli_test.sh
                                         $<TARGET_FILE:arm-model>)
add_test(NAME arm_lyapunov_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/arm_lyapunov_cli_test.sh
                                       $<TARGET_FILE:arm-lyapunov>)
arm_add_test(messages_decode_test SOURCES messages/decode_test.cpp LIBS arm_messages)
# lyapunov_report_t version 1, generated from a copy of its .lcm file (messages/legacy/): the
# fingerprint messages/include/arm/messages/legacy_fingerprints.hpp hard-codes, and the layout it
# assumes, are checked against what lcm-gen makes of the old definition.
# arm_state_t version 1 likewise (before the contacts were appended).
set(_legacy_out ${CMAKE_CURRENT_BINARY_DIR}/legacy_messages)
set(_legacy_lcm ${CMAKE_CURRENT_SOURCE_DIR}/messages/legacy/lyapunov_report_t_v1.lcm
                ${CMAKE_CURRENT_SOURCE_DIR}/messages/legacy/arm_state_t_v1.lcm)
add_custom_command(
  OUTPUT ${_legacy_out}/arm_msgs_v1/lyapunov_report_t.hpp ${_legacy_out}/arm_msgs_v1/arm_state_t.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_legacy_out}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${_legacy_out} ${_legacy_lcm}
  DEPENDS ${_legacy_lcm}
  COMMENT "lcm-gen: lyapunov_report_t and arm_state_t version 1 for messages_legacy_fingerprint_test"
  VERBATIM)
add_custom_target(arm_legacy_messages_gen DEPENDS ${_legacy_out}/arm_msgs_v1/lyapunov_report_t.hpp
                                                  ${_legacy_out}/arm_msgs_v1/arm_state_t.hpp)
arm_add_test(messages_legacy_fingerprint_test SOURCES messages/legacy_fingerprint_test.cpp
             LIBS arm_messages)
add_dependencies(messages_legacy_fingerprint_test arm_legacy_messages_gen)
target_include_directories(messages_legacy_fingerprint_test SYSTEM PRIVATE ${_legacy_out})
arm_add_test(messages_auth_test SOURCES messages/message_auth_test.cpp LIBS arm_messages arm_message_auth)
arm_add_test(messages_sender_seq_memory_test SOURCES messages/sender_seq_memory_test.cpp
             LIBS arm_sender_seq_memory)
arm_add_test(messages_live_sequence_test SOURCES messages/live_sequence_test.cpp
             LIBS arm_sender_seq_memory)
add_test(NAME robot_files_are_sourced_and_consistent
         COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/launch/robots/check_robots.py)
add_test(NAME puma560_urdf_is_generated_from_its_dh_table
         COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/launch/robots/gen_puma560_urdf.py --check)
arm_add_test(plant_dynamics_test SOURCES plant/plant_dynamics_test.cpp LIBS arm_test_support arm_plant)
arm_add_test(plant_actuator_test SOURCES plant/actuator_test.cpp LIBS arm_test_support arm_plant)
arm_add_test(plant_io_test SOURCES plant/plant_io_test.cpp LIBS arm_test_support arm_plant)
arm_add_test(plant_contact_test SOURCES plant/contact_test.cpp LIBS arm_test_support arm_plant)
arm_add_test(plant_integrator_test SOURCES plant/integrator_test.cpp
             LIBS arm_test_support arm_plant)
# It interposes malloc to count allocations, which the sanitizers' own allocator replaces (the
# binary crashes under ASan): normal builds only.
if(NOT ARM_SANITIZE)
  arm_add_test(plant_step_allocation_test SOURCES plant/step_allocation_test.cpp
               LIBS arm_test_support arm_plant)
  # Replaces operator new to see each decode's largest allocation.
  arm_add_test(messages_decode_count_bound_test SOURCES messages/decode_count_bound_test.cpp
               LIBS arm_messages)
  target_compile_definitions(messages_decode_count_bound_test
                             PRIVATE ARM_FUZZ_CORPUS_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz/corpus")
else()
  # The canary: each mode commits one error, and its test passes only if the sanitizer's report
  # is in the output (PASS_REGULAR_EXPRESSION ignores the exit status), so a sanitized build whose
  # sanitizers were silently off fails here.
  add_executable(sanitizer_canary support/sanitizer_canary.cpp)
  target_link_libraries(sanitizer_canary PRIVATE Eigen3::Eigen)
  foreach(_mode_report IN ITEMS "heap|AddressSanitizer: heap-buffer-overflow"
                                "overflow|runtime error: signed integer overflow"
                                "eigen|AddressSanitizer: heap-buffer-overflow")
    string(REPLACE "|" ";" _pair "${_mode_report}")
    list(GET _pair 0 _mode)
    list(GET _pair 1 _report)
    add_test(NAME sanitizer_canary_reports_${_mode} COMMAND sanitizer_canary ${_mode})
    # Exit instead of abort after the report (tools/sanitize.sh sets abort_on_error=1, and ctest
    # fails a test killed by a signal whatever its output).
    set_tests_properties(sanitizer_canary_reports_${_mode} PROPERTIES
                         PASS_REGULAR_EXPRESSION "${_report}"
                         ENVIRONMENT "ASAN_OPTIONS=abort_on_error=0:halt_on_error=1;UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
  endforeach()
endif()
# Reaches into the plant's Bullet internals (plant/src): Bullet's headers and double precision.
arm_add_test(plant_bullet_tree_dynamics_test
             SOURCES plant/bullet_tree_dynamics_test.cpp
             LIBS arm_test_support arm_plant BulletDynamics-float64 LinearMath-float64)
target_include_directories(plant_bullet_tree_dynamics_test PRIVATE ${PROJECT_SOURCE_DIR}/plant/src)
target_include_directories(plant_bullet_tree_dynamics_test SYSTEM PRIVATE /usr/include/bullet)
target_compile_definitions(plant_bullet_tree_dynamics_test PRIVATE BT_USE_DOUBLE_PRECISION)
add_test(NAME lint_clang_format COMMAND ${CMAKE_SOURCE_DIR}/tools/lint.sh format ${CMAKE_SOURCE_DIR})
add_test(NAME lint_clang_tidy COMMAND ${CMAKE_SOURCE_DIR}/tools/lint.sh tidy ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
# COST: ctest -j starts the costliest tests first when it has no timing data yet (a fresh
# clone), so the long clang-tidy run overlaps the rest of the suite instead of starting last.
set_tests_properties(lint_clang_tidy PROPERTIES TIMEOUT 1800 COST 1000)

# The MJCF arm of the plant benchmark (bench/mjcf_from_model.cpp) is the model library's arm.
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
arm_add_test(mjcf_from_model_test
             SOURCES bench/mjcf_from_model_test.cpp
                     ${PROJECT_SOURCE_DIR}/bench/mjcf_from_model.cpp
             LIBS arm_test_support arm_model ${MUJOCO_LIBRARY})
target_include_directories(mjcf_from_model_test PRIVATE ${PROJECT_SOURCE_DIR}/bench
                           ${PROJECT_SOURCE_DIR}/tests/model ${MUJOCO_INCLUDE_DIR})
include(plant_node/CMakeLists.txt)
include(task/CMakeLists.txt)
include(planner/CMakeLists.txt)
include(controller/CMakeLists.txt)
include(controller_node/CMakeLists.txt)
include(plugin/CMakeLists.txt)
include(bench_support/CMakeLists.txt)
include(launch/CMakeLists.txt)
include(armlog/CMakeLists.txt)
include(tools/CMakeLists.txt)
include(viewer/CMakeLists.txt)
add_subdirectory(safety)
add_subdirectory(fuzz)

# The installed copy (cmake --install) works without the source and build trees.
add_test(NAME installed_tree_works_outside_the_source_tree
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/installed_tree_works_outside_the_source_tree_test.sh
                 ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:controller_plugin_swap_memq_test>)
