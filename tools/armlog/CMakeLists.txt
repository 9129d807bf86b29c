# armlog: tools over LCM logs (info, csv, mcap, plot, play, resim, replay-controller).
#   arm_log_reader  the checked log reader alone (fmt, and the message headers for the
#                   fingerprints of earlier message versions): every reader of logs in the
#                   project uses it (armlog, arm-scenario report, the viewer, the log-reading tests)
#   armlog_lib      the subcommands as functions (tests call them in-process)
#   armlog          the command line
add_library(arm_log_reader STATIC log_reader.cpp)
target_include_directories(arm_log_reader PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_log_reader PUBLIC fmt::fmt PRIVATE arm_messages)

# The bus types' definitions (messages/*.lcm) as JSON compiled in: csv's columns, the generic
# decoder and MCAP's JSON Schemas come from them, so a renamed or added field needs no edit here.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
file(GLOB ARMLOG_LCM_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/messages/*.lcm)
# lcm_schema.json: the same JSON as a file, for the tests that build messages from it.
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/lcm_schema_data.cpp ${CMAKE_CURRENT_BINARY_DIR}/lcm_schema.json
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/lcm_schema.py --cpp
          ${CMAKE_CURRENT_BINARY_DIR}/lcm_schema_data.cpp ${ARMLOG_LCM_FILES}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/lcm_schema.py --json
          ${CMAKE_CURRENT_BINARY_DIR}/lcm_schema.json ${ARMLOG_LCM_FILES}
  DEPENDS ${ARMLOG_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_schema.py
  COMMENT "lcm_schema.py: messages/*.lcm as JSON for armlog"
  VERBATIM)
add_library(arm_lcm_schema STATIC lcm_schema.cpp ${CMAKE_CURRENT_BINARY_DIR}/lcm_schema_data.cpp)
target_include_directories(arm_lcm_schema PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_lcm_schema PUBLIC fmt::fmt nlohmann_json::nlohmann_json)

add_library(armlog_lib STATIC message_types.cpp common.cpp info.cpp csv.cpp mcap.cpp plot.cpp
                              play.cpp resim.cpp replay_controller.cpp)
target_include_directories(armlog_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# arm_plant_gate: the plant node's CommandGate and wire-count checks (resim, payload checks);
# arm_plant_core: the plant node's core (resim runs it);
# arm_controller_core: the controller node's core (replay-controller runs it) and its wire-count
# checks for states, selects and references; arm_scenario: resim's plant obstacles.
target_link_libraries(armlog_lib PUBLIC arm_scenario arm_controller_plugins arm_log_reader arm_lcm_schema arm_messages arm_planner_io arm_plant arm_plant_gate arm_plant_core arm_model
                      arm_controller_switch arm_controller_core fmt::fmt nlohmann_json::nlohmann_json)

add_executable(armlog main.cpp)
target_compile_options(armlog PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(armlog PRIVATE arm_node_support armlog_lib arm_plugin_option CLI11::CLI11 fmt::fmt)
