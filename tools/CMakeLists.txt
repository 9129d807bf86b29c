add_executable(arm-model arm_model/main.cpp arm_model/report.cpp)
target_compile_options(arm-model PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(arm-model PRIVATE arm_node_support arm_model CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(arm-model PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")
add_subdirectory(arm_directory)
add_subdirectory(armlog)
add_subdirectory(arm_viewer)
add_executable(arm-lyapunov arm_lyapunov/main.cpp)
target_compile_options(arm-lyapunov PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(arm-lyapunov PRIVATE arm_node_support arm_controller arm_plugin_option arm_plant arm_scenario arm_model CLI11::CLI11
                      fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(arm-lyapunov PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")
# arm-law-check: the law conformance checks on a plugin's laws.
add_executable(arm-law-check arm_law_check/main.cpp)
target_compile_options(arm-law-check PRIVATE ${ARM_COLD_CODE_OPTIONS})
target_link_libraries(arm-law-check PRIVATE arm_node_support arm_law_conformance arm_plugin_option
                      arm_model CLI11::CLI11 fmt::fmt)
add_subdirectory(arm_relay)
add_subdirectory(arm_logger)
