# Programs built on the scenario library. Added from launch/scenario/CMakeLists.txt.
#   arm_scenario_nodes  a loaded scenario as the nodes' options (arm-sim, the tests)
#                       and the fleet: N arms of a scenario on one bus in one thread (--arms)
#   arm_run_report      a run read back from its LCM log, and the scenario's expect: checks
#   arm-sim             plant + controller in one process over memq://, writing the log itself
#                       (--viewer: the browser viewer's bridge in the same process)
#   arm-scenario        check scenario files; report a run from its log
add_library(arm_scenario_nodes scenario_nodes.cpp fleet.cpp)
target_include_directories(arm_scenario_nodes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_scenario_nodes PUBLIC arm_scenario arm_controller_node arm_plant_node
                      arm_planner_node PRIVATE fmt::fmt)

# What ran, as the first event of a run's log (provenance_t): the scenario, robot and model
# files and the build. The source revision is the git commit when the build was configured
# ("-dirty" with uncommitted changes), "unknown" outside a git checkout.
set(ARM_SOURCE_REVISION unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  RESULT_VARIABLE _rev_rc OUTPUT_VARIABLE _rev ERROR_QUIET
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(_rev_rc EQUAL 0 AND _rev MATCHES "^[0-9a-f]+$")
    set(ARM_SOURCE_REVISION ${_rev})
    execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} RESULT_VARIABLE _st_rc
                    OUTPUT_VARIABLE _st ERROR_QUIET)
    if(_st_rc EQUAL 0 AND NOT _st STREQUAL "")
      string(APPEND ARM_SOURCE_REVISION "-dirty")
    endif()
  endif()
endif()
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(arm_provenance provenance.cpp)
target_include_directories(arm_provenance PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_provenance PUBLIC arm_scenario arm_messages arm_bus_log
                      PRIVATE arm_node_support OpenSSL::Crypto fmt::fmt)
target_compile_definitions(arm_provenance PRIVATE ARM_PROJECT_VERSION="${PROJECT_VERSION}"
                           ARM_SOURCE_REVISION="${ARM_SOURCE_REVISION}"
                           ARM_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

add_library(arm_run_report run_report.cpp run_report_checks.cpp)
target_include_directories(arm_run_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_run_report PUBLIC arm_scenario PRIVATE arm_log_reader arm_messages arm_provenance
                      fmt::fmt)

add_executable(arm-sim arm_sim_main.cpp)
target_compile_options(arm-sim PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(arm-sim PRIVATE arm_node_support arm_scenario_nodes arm_viewer_bridge arm_bus_log arm_provenance CLI11::CLI11 fmt::fmt
                      PkgConfig::LCM)

add_executable(arm-scenario arm_scenario_main.cpp)
target_compile_options(arm-scenario PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(arm-scenario PRIVATE arm_node_support arm_run_report CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json)
