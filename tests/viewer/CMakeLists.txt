# Tests of the viewer (tools/arm_viewer). Added from tests/CMakeLists.txt.
#   viewer_bridge_test   the bridge's JSON, its page commands and bad input, the log index
#   viewer_browser_*     the page in headless Chromium (Debian's chromium, driven by npm's
#                        playwright-core from tools/arm_viewer/node_modules); they skip (77) when
#                        either is missing. Screenshots go to <build>/tests/viewer/artefacts.
set(_tv ${CMAKE_CURRENT_LIST_DIR})
# Not arm_add_test: its tests get the prefix "viewer_bridge." so that ctest -R viewer runs them.
add_executable(viewer_bridge_test ${_tv}/viewer_bridge_test.cpp)
target_link_libraries(viewer_bridge_test PRIVATE arm_viewer_bridge arm_controller_plugins arm_model
                      fmt::fmt GTest::gtest GTest::gtest_main)
# The law list with a plugin loaded: the plugin tests' library (tests/plugin).
target_compile_definitions(viewer_bridge_test PRIVATE
                           ARM_CUSTOM_LAW_PLUGIN="$<TARGET_FILE:arm_custom_law_plugin>")
add_dependencies(viewer_bridge_test arm_custom_law_plugin)
target_include_directories(viewer_bridge_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
gtest_discover_tests(viewer_bridge_test TEST_PREFIX "viewer_bridge." DISCOVERY_TIMEOUT 60)

find_program(NODE_PROGRAM node)
set(_viewer_artefacts ${CMAKE_BINARY_DIR}/tests/viewer/artefacts)
foreach(_case live_arm_moves_and_select_swaps replay_seek_shows_logged_state)
  if(NODE_PROGRAM)
    add_test(NAME viewer_browser_${_case}
             COMMAND ${NODE_PROGRAM} ${_tv}/browser_test.mjs ${_case}
                     --arm-sim $<TARGET_FILE:arm-sim> --arm-viewer $<TARGET_FILE:arm-viewer>
                     --armlog $<TARGET_FILE:armlog>
                     --modules ${PROJECT_SOURCE_DIR}/tools/arm_viewer/node_modules
                     --out ${_viewer_artefacts})
  else()
    add_test(NAME viewer_browser_${_case} COMMAND sh -c "echo 'node is not installed'; exit 77")
  endif()
  set_tests_properties(viewer_browser_${_case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60
                       LABELS "viewer;wallclock")
endforeach()
