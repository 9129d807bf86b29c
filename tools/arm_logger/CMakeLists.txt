# arm-logger: records the bus to an LCM log with a deep receive queue (lcm-logger drops at 30
# queued messages). The BusLog class is also arm-sim's log of its memq:// bus.
add_library(arm_bus_log bus_log.cpp)
target_include_directories(arm_bus_log PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_bus_log PUBLIC PkgConfig::LCM PRIVATE fmt::fmt)
add_executable(arm-logger main.cpp)
# arm_provenance (launch/sim): --scenario, the run's provenance as the log's first event.
target_link_libraries(arm-logger PRIVATE arm_directory_reader arm_bus_log arm_provenance arm_node_support CLI11::CLI11
                      fmt::fmt)
