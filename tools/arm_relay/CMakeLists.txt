# arm-relay: the fault-injection relay. The fault model is a library without
# LCM, tested on its own (tests/tools/relay_fault_model_test.cpp).
add_library(arm_relay_fault_model fault_model.cpp)
target_include_directories(arm_relay_fault_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_relay_fault_model PRIVATE fmt::fmt)
add_executable(arm-relay main.cpp relay_node.cpp)
target_link_libraries(arm-relay PRIVATE arm_relay_fault_model arm_messages arm_node_support
                      CLI11::CLI11 fmt::fmt)
