# armlog: tools over LCM logs (info, csv, plot, play, resim, replay-controller).
#   arm_log_reader  the checked log reader alone (fmt, and the message headers for the
#                   fingerprints of earlier message versions): every reader of logs in the
#                   project uses it (armlog, arm-scenario report, the viewer, the log-reading tests)
#   armlog_lib      the subcommands as functions (tests call them in-process)
#   armlog          the command line
add_library(arm_log_reader STATIC log_reader.cpp)
target_include_directories(arm_log_reader PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_log_reader PUBLIC fmt::fmt PRIVATE arm_messages)

add_library(armlog_lib STATIC message_types.cpp common.cpp info.cpp csv.cpp plot.cpp
                              play.cpp resim.cpp replay_controller.cpp)
target_include_directories(armlog_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# arm_plant_gate: the plant node's CommandGate and wire-count checks (resim, payload checks);
# arm_plant_command_fields: the node's arm_command_t -> CommandFields copy (resim);
# arm_controller_node: its wire-count checks for states, selects and references.
target_link_libraries(armlog_lib PUBLIC arm_log_reader arm_messages arm_planner_io arm_plant arm_plant_gate arm_plant_command_fields arm_model
                      arm_controller_switch arm_controller_node fmt::fmt nlohmann_json::nlohmann_json)

add_executable(armlog main.cpp)
target_link_libraries(armlog PRIVATE armlog_lib CLI11::CLI11 fmt::fmt)
