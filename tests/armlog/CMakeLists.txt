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
