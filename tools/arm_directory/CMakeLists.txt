# The directory of running arms (messages/arm_directory_t.lcm): the reader armctl, arm-viewer and
# arm-logger use for --arm PREFIX, and arm-directory, which arm-launch --arms runs to publish it.
add_library(arm_directory_reader arm_directory.cpp)
target_include_directories(arm_directory_reader PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_directory_reader PUBLIC arm_messages PRIVATE arm_node_support fmt::fmt)
add_executable(arm-directory main.cpp)
target_compile_options(arm-directory PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(arm-directory PRIVATE arm_directory_reader arm_messages arm_node_support
                      CLI11::CLI11 fmt::fmt)
