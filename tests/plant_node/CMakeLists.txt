# Tests of the arm-plant node. Included from tests/CMakeLists.txt (include(plant_node/CMakeLists.txt)),
# so paths are given from this file's directory.
set(_pn ${CMAKE_CURRENT_LIST_DIR})
arm_add_test(plant_command_gate_test SOURCES ${_pn}/command_gate_test.cpp LIBS arm_plant_gate)
# The node's decisions without a bus (PlantCore on an injected clock: no wall time).
arm_add_test(plant_core_test SOURCES ${_pn}/plant_core_test.cpp LIBS arm_plant_core arm_model)
# (its realtime watchdog case runs on the wall clock: label wallclock, tests/CMakeLists.txt)
arm_add_test(plant_node_memq_test SOURCES ${_pn}/plant_node_memq_test.cpp LIBS arm_plant_node arm_model
             LABELS wallclock)

# The bus test: arm-plant and a test client in their own network namespace over udpm://.
add_executable(plant_bus_client ${_pn}/plant_bus_client.cpp)
target_link_libraries(plant_bus_client PRIVATE arm_messages CLI11::CLI11 fmt::fmt)
add_test(NAME plant_bus_netns_test
         COMMAND ${_pn}/plant_bus_netns_test.sh $<TARGET_FILE:arm-plant> $<TARGET_FILE:plant_bus_client>)
set_tests_properties(plant_bus_netns_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS wallclock)

# The command line: one-line errors with exit 2, --duration, SIGINT/SIGTERM (memq://, no network).
add_test(NAME arm_plant_cli COMMAND ${_pn}/arm_plant_cli_test.sh $<TARGET_FILE:arm-plant>)
set_tests_properties(arm_plant_cli PROPERTIES LABELS wallclock)
