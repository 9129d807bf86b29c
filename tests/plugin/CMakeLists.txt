# Control-law plugins (arm/controller/plugin.hpp); included from tests/CMakeLists.txt.
#   arm_custom_law_plugin   examples/custom_law's plugin, built in this tree from its sources
#   arm_test_plugin_*       deliberately broken plugins the loader must refuse
set(_pl ${CMAKE_CURRENT_LIST_DIR})
set(_custom_law ${PROJECT_SOURCE_DIR}/examples/custom_law/src)
add_library(arm_custom_law_plugin MODULE ${_custom_law}/bounded_spring_pd.cpp ${_custom_law}/plugin.cpp)
target_link_libraries(arm_custom_law_plugin PRIVATE arm_controller)
foreach(_bad wrong_version no_register not_a colliding nonconforming)
  add_library(arm_test_plugin_${_bad} MODULE ${_pl}/${_bad}_plugin.cpp)
  target_link_libraries(arm_test_plugin_${_bad} PRIVATE arm_controller)
endforeach()
set(_plugin_files
    ARM_CUSTOM_LAW_PLUGIN="$<TARGET_FILE:arm_custom_law_plugin>"
    ARM_WRONG_VERSION_PLUGIN="$<TARGET_FILE:arm_test_plugin_wrong_version>"
    ARM_NO_REGISTER_PLUGIN="$<TARGET_FILE:arm_test_plugin_no_register>"
    ARM_NOT_A_PLUGIN="$<TARGET_FILE:arm_test_plugin_not_a>"
    ARM_COLLIDING_PLUGIN="$<TARGET_FILE:arm_test_plugin_colliding>")

arm_add_test(controller_plugin_loader_test SOURCES ${_pl}/plugin_loader_test.cpp
             LIBS arm_controller_plugins arm_law_conformance arm_controller arm_plant)
target_compile_definitions(controller_plugin_loader_test PRIVATE ${_plugin_files})
add_dependencies(controller_plugin_loader_test arm_custom_law_plugin arm_test_plugin_wrong_version
                 arm_test_plugin_no_register arm_test_plugin_not_a arm_test_plugin_colliding)

# The plugin's law swapped in over memq:// while the arm moves (ARM_TEST_PLUGIN overrides which
# library: the install test points it at the plugin it built out of tree).
arm_add_test(controller_plugin_swap_memq_test SOURCES ${_pl}/plugin_swap_memq_test.cpp
             LIBS arm_controller_plugins arm_controller_node arm_plant_node arm_planner_io arm_model)
target_include_directories(controller_plugin_swap_memq_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/controller_node)
target_compile_definitions(controller_plugin_swap_memq_test PRIVATE ${_plugin_files})
add_dependencies(controller_plugin_swap_memq_test arm_custom_law_plugin)

# arm-controller --plugin on the command line: a loaded law is listed, bad plugins exit 2.
add_test(NAME arm_controller_plugin_cli
         COMMAND ${_pl}/arm_controller_plugin_cli_test.sh $<TARGET_FILE:arm-controller>
                 $<TARGET_FILE:arm_custom_law_plugin> $<TARGET_FILE:arm_test_plugin_wrong_version>
                 $<TARGET_FILE:arm_test_plugin_no_register> $<TARGET_FILE:arm_test_plugin_colliding>)

# arm-law-check: the conformance checks on a plugin's laws, per law and check, and its exit codes.
add_test(NAME arm_law_check_plugin_cli
         COMMAND ${_pl}/arm_law_check_cli_test.sh $<TARGET_FILE:arm-law-check>
                 $<TARGET_FILE:arm_custom_law_plugin> $<TARGET_FILE:arm_test_plugin_nonconforming>
                 $<TARGET_FILE:arm_test_plugin_wrong_version>)

# A scenario's controller.plugins: arm-sim runs a swap to the plugin's law, arm-scenario report
# checks it from the log; bad plugins refused by arm-scenario check.
add_test(NAME plugin_scenario_swap_runs_and_reports
         COMMAND ${_pl}/plugin_scenario_test.sh $<TARGET_FILE:arm-sim> $<TARGET_FILE:arm-scenario>
                 $<TARGET_FILE:arm_custom_law_plugin> $<TARGET_FILE:arm_test_plugin_wrong_version>
                 $<TARGET_FILE:armlog>)

# --plugin on armctl laws, arm-lyapunov and arm-viewer: the plugin's law listed and analysed; bad
# plugins refused with arm-controller's message, exit 2.
add_test(NAME tools_plugin_option_lists_and_refuses
         COMMAND ${_pl}/tools_plugin_cli_test.sh $<TARGET_FILE:armctl> $<TARGET_FILE:arm-lyapunov>
                 $<TARGET_FILE:arm-viewer> $<TARGET_FILE:arm_custom_law_plugin>
                 $<TARGET_FILE:arm_test_plugin_wrong_version>)
