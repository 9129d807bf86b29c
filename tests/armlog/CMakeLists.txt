# Tests of armlog. Included from tests/CMakeLists.txt (include(armlog/CMakeLists.txt)); paths
# are given from this file's directory.
set(_al ${CMAKE_CURRENT_LIST_DIR})
# Recorded runs: plant and controller nodes in lockstep on one memq:// LCM, logged from ".*".
add_library(armlog_log_maker STATIC ${_al}/log_maker.cpp)
target_link_libraries(armlog_log_maker PUBLIC arm_plant_node arm_controller_node arm_model arm_messages)
target_compile_definitions(armlog_log_maker PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")
target_include_directories(armlog_log_maker PUBLIC ${_al})
# GCC 12 at -O3 reports -Warray-bounds inside lcm_coretypes.h when it inlines a small message's
# encode() into these helpers (a false positive: the buffer is getEncodedSize() bytes and encode
# checks it); the file publishes only well-formed messages.
target_compile_options(armlog_log_maker PRIVATE -Wno-array-bounds)

arm_add_test(armlog_test SOURCES ${_al}/armlog_test.cpp
             LIBS armlog_lib armlog_log_maker nlohmann_json::nlohmann_json)

add_executable(armlog_make_log ${_al}/make_log_main.cpp)
target_link_libraries(armlog_make_log PRIVATE armlog_log_maker)
add_test(NAME armlog_cli COMMAND ${_al}/armlog_cli_test.sh $<TARGET_FILE:armlog>
                                 $<TARGET_FILE:armlog_make_log>)

# The logs in other tools. Both run on a recorded run (armlog_make_log) and on a log with
# messages of every type (every_type_log.py, from lcm-gen's Python types):
#   armlog_python_tables_match_csv   tools/python/arm_logs against armlog csv, cell for cell
#   armlog_mcap_reads_back_in_mcap_core  armlog mcap read by npm's @mcap/core, against armlog csv
# The second skips (77) without node or without tools/arm_viewer/node_modules/@mcap/core.
find_program(NODE_PROGRAM node)
foreach(_case python mcap)
  if(_case STREQUAL "python")
    set(_name armlog_python_tables_match_csv)
  else()
    set(_name armlog_mcap_reads_back_in_mcap_core)
  endif()
  add_test(NAME ${_name}
           COMMAND ${_al}/other_tools_test.sh ${_case} $<TARGET_FILE:armlog>
                   $<TARGET_FILE:armlog_make_log> ${CMAKE_BINARY_DIR}/python
                   ${CMAKE_BINARY_DIR}/tools/armlog/lcm_schema.json
                   ${PROJECT_SOURCE_DIR}/tools/arm_viewer/node_modules "${NODE_PROGRAM}")
  set_tests_properties(${_name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
