# The arm-plant node. Added from plant/CMakeLists.txt with add_subdirectory(node).
#   arm_plant_gate  pure acceptance rules (CommandGate) and wire-format count checks: no LCM, no Bullet
#   arm_plant_command_fields  arm_command_t -> CommandFields (the generated message header, no
#                   LCM calls): the node, armlog's resim and the fuzz harness share it
#   arm_plant_state_fill  arm_state_t from the plant, its gate and the node's fields: the node and
#                   armlog's resim share it
#   arm_plant_core  PlantCore: every decision of the node (commands, sim controls, task
#                   objectives' obstacles, watchdog, stepping in both clocks, the states to publish) with no LCM instance, bus
#                   messages only as data: the node and armlog's resim run it
#   arm_plant_node  the node's loop (PlantNode): PlantCore over an lcm::LCM it is given
#   arm_plant_scenario  the plant's part of a scenario file (plant_scenario.hpp), for arm-plant
#                   --scenario and the scenario library: no LCM instance
#   arm-plant       the command line
add_library(arm_plant_gate command_gate.cpp wire_check.cpp)
target_include_directories(arm_plant_gate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_plant_gate PUBLIC arm_sender_seq_memory PRIVATE fmt::fmt)

add_library(arm_plant_command_fields command_fields.cpp)
target_link_libraries(arm_plant_command_fields PUBLIC arm_plant_gate arm_messages)

add_library(arm_plant_state_fill state_fill.cpp)
target_link_libraries(arm_plant_state_fill PUBLIC arm_plant_gate arm_plant arm_messages)

add_library(arm_plant_core plant_core.cpp plant_core_inputs.cpp)
target_include_directories(arm_plant_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_plant_core PUBLIC arm_plant_gate arm_plant_command_fields arm_plant_state_fill arm_plant arm_model arm_messages arm_message_auth arm_node_support arm_planner_io PRIVATE fmt::fmt)

add_library(arm_plant_node plant_node.cpp)
target_include_directories(arm_plant_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_plant_node PUBLIC arm_plant_core PRIVATE fmt::fmt)

add_library(arm_plant_scenario plant_scenario.cpp)
target_include_directories(arm_plant_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_plant_scenario PUBLIC arm_plant_core arm_plant arm_config arm_task
                      PRIVATE arm_planner_io fmt::fmt)

add_executable(arm-plant arm_plant_main.cpp)
target_compile_options(arm-plant PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(arm-plant PRIVATE arm_node_support arm_plant_node arm_plant_scenario CLI11::CLI11
                      fmt::fmt)
target_compile_definitions(arm-plant PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")
