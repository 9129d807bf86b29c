# Tests of the hot-swap switch and the arm-controller node. Included from tests/CMakeLists.txt
# (include(controller_node/CMakeLists.txt)); paths are given from this file's directory.
set(_cn ${CMAKE_CURRENT_LIST_DIR})
arm_add_test(controller_law_switch_test SOURCES ${_cn}/law_switch_test.cpp
             LIBS arm_controller_switch arm_plant arm_model)
# (its realtime case runs the node on the wall clock: label wallclock, tests/CMakeLists.txt)
arm_add_test(controller_node_memq_test SOURCES ${_cn}/controller_node_memq_test.cpp
             LIBS arm_controller_node arm_plant_node arm_planner_io arm_model LABELS wallclock)
arm_add_test(controller_authentication_memq_test SOURCES ${_cn}/authentication_memq_test.cpp
             LIBS arm_controller_node arm_plant_node arm_planner_io arm_model)
add_test(NAME arm_controller_cli COMMAND ${_cn}/arm_controller_cli_test.sh $<TARGET_FILE:arm-controller>)
set_tests_properties(arm_controller_cli PROPERTIES LABELS wallclock)

# Two processes on a real bus: arm-plant and arm-controller in lockstep over udpm:// in a network
# namespace the test creates and always removes, with a swap requested over the bus by armctl; two
# runs, and the same scenario in one process over memq (arm-sim), agree byte for byte.
add_test(NAME lockstep_two_process_netns_test
         COMMAND ${_cn}/lockstep_two_process_netns_test.sh $<TARGET_FILE:arm-plant> $<TARGET_FILE:arm-controller>
                 $<TARGET_FILE:armctl> $<TARGET_FILE:arm-sim> $<TARGET_FILE:arm-logger>)
set_tests_properties(lockstep_two_process_netns_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                     LABELS wallclock)
arm_add_test(controller_objective_memq_test SOURCES ${_cn}/objective_memq_test.cpp
             LIBS arm_controller_node arm_plant_node arm_planner_io arm_model)
arm_add_test(controller_parameter_estimate_wire_test SOURCES ${_cn}/parameter_estimate_wire_test.cpp
             LIBS arm_controller_node arm_model)
arm_add_test(controller_reference_decoding_thread_memq_test
             SOURCES ${_cn}/reference_decoding_thread_memq_test.cpp
             LIBS arm_controller_node arm_plant_node arm_planner_io arm_model LABELS wallclock)
arm_add_test(controller_forged_state_memq_test SOURCES ${_cn}/forged_state_memq_test.cpp
             LIBS arm_controller_node arm_plant_node arm_planner_io arm_model)
# The controller's configuration and its YAML reader (the scenario's controller: section).
arm_add_test(controller_config_test SOURCES ${_cn}/controller_config_test.cpp
             LIBS arm_controller_config arm_model)
# The controller core and its parts without a bus (decoded messages in, a recording publisher out).
arm_add_test(controller_core_test SOURCES ${_cn}/controller_core_test.cpp
             LIBS arm_controller_core arm_model)
arm_add_test(controller_reference_in_force_test SOURCES ${_cn}/reference_in_force_test.cpp
             LIBS arm_controller_core)
arm_add_test(controller_selection_schedule_test SOURCES ${_cn}/selection_schedule_test.cpp
             LIBS arm_controller_core)
arm_add_test(controller_lyapunov_reporter_test SOURCES ${_cn}/lyapunov_reporter_test.cpp
             LIBS arm_controller_core arm_model)
