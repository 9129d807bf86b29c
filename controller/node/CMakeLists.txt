# The arm-controller node. Added from controller/CMakeLists.txt with add_subdirectory(node).
#   arm_controller_switch  LawSwitch (hot-swap with a torque-jump bound): pure, no LCM. Its source
#                          lives in controller/src; it is built here so that arm_controller's
#                          list stays as it is (moving it into arm_controller is a one-line change)
#   arm_controller_config  ControllerConfig, its checks and its YAML reader (the scenario's
#                          controller: section): no LCM
#   arm_controller_core    ControllerCore and its parts (options, reference in force, schedule,
#                          Lyapunov reports, input checks, the reference thread): no LCM instance,
#                          bus messages only as data
#   arm_controller_node    ControllerNode: ControllerCore over an lcm::LCM it is given
#   arm_controller_scenario  the controller's part of a scenario file (controller_scenario.hpp),
#                          for arm-controller --scenario
#   arm_plugin_option      the `--plugin FILE` option and its error, which arm-controller and
#                          the tools that name laws (armctl, arm-lyapunov, arm-viewer, ...) share
#   arm-controller         the command line
# Paths are from this file's directory (CMAKE_CURRENT_LIST_DIR), so it also works by include().
set(_cnode ${CMAKE_CURRENT_LIST_DIR})
add_library(arm_controller_switch ${_cnode}/../src/law_switch.cpp)
target_link_libraries(arm_controller_switch PUBLIC arm_controller PRIVATE fmt::fmt)

add_library(arm_controller_config ${_cnode}/controller_config.cpp)
target_include_directories(arm_controller_config PUBLIC ${_cnode})
target_link_libraries(arm_controller_config PUBLIC arm_controller arm_model
                      PRIVATE arm_controller_yaml fmt::fmt)

add_library(arm_controller_core ${_cnode}/controller_core.cpp ${_cnode}/controller_core_inputs.cpp
            ${_cnode}/controller_core_reports.cpp ${_cnode}/controller_options.cpp
            ${_cnode}/lyapunov_reporter.cpp ${_cnode}/reference_in_force.cpp
            ${_cnode}/selection_schedule.cpp ${_cnode}/controller_wire.cpp
            ${_cnode}/parameter_estimate_wire.cpp ${_cnode}/objective_input.cpp
            ${_cnode}/reference_input.cpp ${_cnode}/reference_decoder.cpp)
target_include_directories(arm_controller_core PUBLIC ${_cnode})
target_link_libraries(arm_controller_core PUBLIC arm_controller_config arm_controller_switch arm_model arm_messages arm_message_auth arm_node_support arm_sender_seq_memory
                      PRIVATE arm_planner_io fmt::fmt Threads::Threads)

add_library(arm_controller_node ${_cnode}/controller_node.cpp)
target_include_directories(arm_controller_node PUBLIC ${_cnode})
target_link_libraries(arm_controller_node PUBLIC arm_controller_core PRIVATE fmt::fmt)

add_library(arm_controller_scenario ${_cnode}/controller_scenario.cpp)
target_include_directories(arm_controller_scenario PUBLIC ${_cnode})
target_link_libraries(arm_controller_scenario PUBLIC arm_controller_core arm_config
                      PRIVATE arm_planner_io)

add_library(arm_plugin_option ${_cnode}/plugin_option.cpp)
target_include_directories(arm_plugin_option PUBLIC ${_cnode})
target_link_libraries(arm_plugin_option PUBLIC arm_controller_plugins PRIVATE CLI11::CLI11 fmt::fmt)

add_executable(arm-controller ${_cnode}/arm_controller_main.cpp)
target_compile_options(arm-controller PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(arm-controller PRIVATE arm_node_support arm_controller_node arm_plugin_option
                      arm_controller_scenario arm_plant CLI11::CLI11 fmt::fmt)
