# libFuzzer harnesses (docs/hardening.md). With ARM_FUZZ=ON (clang) each harness is a libFuzzer
# binary (-fsanitize=fuzzer; the whole build is instrumented with fuzzer-no-link,address,
# undefined by the top-level CMakeLists.txt). In the sanitized clang tree (tools/sanitize.sh)
# they are libFuzzer binaries as well, with coverage only in the harnesses and the receive and
# sequence code they drive (ARM_FUZZ_COVERED below), and that tree runs the short fuzz run.
# Otherwise (GCC) the same sources link a small driver (standalone_driver.cpp) that runs every
# corpus file once: the fuzz_corpus_* ctest tests.
#
#   msg_<type>   one per messages/*.lcm: the type's receive path as the nodes run it
#                (message_paths.cpp)
#   robot_file   model::load_robot on a robot file (YAML)
#   dh_table     model::load_dh_file on a DH table (YAML)
#   urdf         model::load_urdf_string on a URDF document
#   scenario     launch::load_scenario on a scenario file, and parse_gain on its lines
#   log_reader   armlog's LogReader, classify() and field accessors on an LCM log
#   seq_streams  a script of genuine and adversarial messages (seq jumps, replays, session
#                changes) against LiveSequence and CommandGate, checking their promises over time
# Targets: fuzz_messages (the msg_* harnesses), fuzz_messages_quick (those that need no robot
# model: all but task_objective_t, planner_request_t and obstacle_t), fuzz_all, fuzz_corpus_gen.
set(ARM_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(_fz ${CMAKE_CURRENT_SOURCE_DIR})
add_custom_target(fuzz_messages)
add_custom_target(fuzz_all)
set(ARM_LIBFUZZER ${ARM_FUZZ})
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND ARM_SANITIZE MATCHES "address")
  set(ARM_LIBFUZZER ON)
endif()
if(NOT ARM_LIBFUZZER)
  add_library(arm_fuzz_driver OBJECT standalone_driver.cpp)
endif()

# arm_fuzz_harness(<name> [MESSAGE] SOURCES ... LIBS ...)
function(arm_fuzz_harness name)
  cmake_parse_arguments(ARG "MESSAGE" "" "SOURCES;LIBS" ${ARGN})
  set(target fuzz_${name})
  if(ARM_LIBFUZZER)
    add_executable(${target} ${ARG_SOURCES})
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    set(replay ${target} -runs=0 ${ARM_FUZZ_CORPUS}/${name})
    if(name STREQUAL "urdf")  # urdfdom leaks on malformed documents (not ours): see tools/fuzz.sh
      list(INSERT replay 1 -detect_leaks=0)
    endif()
  else()
    add_executable(${target} ${ARG_SOURCES} $<TARGET_OBJECTS:arm_fuzz_driver>)
    set(replay ${target} ${ARM_FUZZ_CORPUS}/${name})
  endif()
  target_link_libraries(${target} PRIVATE ${ARG_LIBS})
  target_include_directories(${target} PRIVATE ${_fz})
  target_compile_definitions(${target} PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")
  add_test(NAME fuzz_corpus_replays_clean_${name} COMMAND ${replay})
  set_tests_properties(fuzz_corpus_replays_clean_${name} PROPERTIES TIMEOUT 120)
  add_dependencies(fuzz_all ${target})
  if(ARG_MESSAGE)
    add_dependencies(fuzz_messages ${target})
  endif()
endfunction()

# armlog's reader and payload checks, and the controller node's wire-count checks, from their
# sources (their libraries pull in the plant and the control laws, which these paths do not use).
add_library(arm_fuzz_armlog STATIC ${PROJECT_SOURCE_DIR}/tools/armlog/log_reader.cpp
                                   ${PROJECT_SOURCE_DIR}/tools/armlog/message_types.cpp
                                   ${PROJECT_SOURCE_DIR}/controller/node/controller_wire.cpp)
target_include_directories(arm_fuzz_armlog PUBLIC ${PROJECT_SOURCE_DIR}/tools/armlog
                                                  ${PROJECT_SOURCE_DIR}/controller/node)
# arm_lcm_schema: the field access by name over the messages/*.lcm definitions.
target_link_libraries(arm_fuzz_armlog PUBLIC arm_messages arm_lcm_schema arm_plant_gate arm_planner_io fmt::fmt)

# The receive paths: arm_fuzz_paths needs no robot model; arm_fuzz_model_paths (task_objective_t,
# planner_request_t, obstacle_t) needs the model, objective and planner-io libraries.
add_library(arm_fuzz_paths STATIC message_paths.cpp)
# arm_directory_reader: the directory entry checks of armctl, arm-viewer and arm-logger --arm.
target_link_libraries(arm_fuzz_paths PUBLIC arm_fuzz_armlog arm_plant_command_fields arm_directory_reader
                                            Eigen3::Eigen)
add_library(arm_fuzz_model_paths STATIC message_paths_model.cpp
                                        ${PROJECT_SOURCE_DIR}/controller/node/objective_input.cpp)
target_link_libraries(arm_fuzz_model_paths PUBLIC arm_fuzz_paths arm_planner_io arm_model)
target_compile_definitions(arm_fuzz_model_paths PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")
set(ARM_FUZZ_MODEL_TYPES task_objective_t planner_request_t obstacle_t)

file(GLOB _fuzz_lcm CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/messages/*.lcm)
add_custom_target(fuzz_messages_quick)
foreach(lcm_file ${_fuzz_lcm})
  get_filename_component(type ${lcm_file} NAME_WE)
  if(type IN_LIST ARM_FUZZ_MODEL_TYPES)
    arm_fuzz_harness(msg_${type} MESSAGE SOURCES message_fuzz.cpp LIBS arm_fuzz_model_paths)
    target_compile_definitions(fuzz_msg_${type} PRIVATE ARM_FUZZ_MODEL_PATH=1)
  else()
    arm_fuzz_harness(msg_${type} MESSAGE SOURCES message_fuzz.cpp LIBS arm_fuzz_paths)
    add_dependencies(fuzz_messages_quick fuzz_msg_${type})
  endif()
  target_compile_definitions(fuzz_msg_${type} PRIVATE ARM_FUZZ_TYPE=${type}
                             ARM_FUZZ_HEADER="arm_msgs/${type}.hpp")
endforeach()

# Findings fixed in this project (messages/harden_generated.cmake): their reproducers, which
# crashed the gcc build's driver with SIGSEGV before the fix, must replay clean.
foreach(type arm_command_t controller_select_t plan_status_t)
  add_test(NAME fuzz_fixed_finding_lcm_string_length_replays_clean_${type}
           COMMAND fuzz_msg_${type} ${ARM_FUZZ_CORPUS}/crash-lcm-string-length-${type})
endforeach()

# A lyapunov_report_t whose num_joints claims 2^31 - 1 joints in 200 bytes: lcm-gen's decode
# allocated 8.5 GB for it (the short fuzz run's out-of-memory finding), and its array size
# overflows an int, so decode then reads past the packet (ASan: heap-buffer-overflow). Every
# reader checks the count first (messages::wire::lyapunov_counts_problem); it must replay clean.
add_test(NAME fuzz_fixed_finding_lyapunov_joint_count_replays_clean
         COMMAND fuzz_msg_lyapunov_report_t ${ARM_FUZZ_CORPUS}/crash-lyapunov-joint-count-allocates)

arm_fuzz_harness(robot_file SOURCES robot_file_fuzz.cpp LIBS arm_model)
arm_fuzz_harness(dh_table SOURCES dh_table_fuzz.cpp LIBS arm_model)
arm_fuzz_harness(urdf SOURCES urdf_fuzz.cpp LIBS arm_model)
arm_fuzz_harness(log_reader SOURCES log_reader_fuzz.cpp LIBS arm_fuzz_armlog)
arm_fuzz_harness(scenario SOURCES scenario_fuzz.cpp LIBS arm_scenario)
# Scripts of a genuine stream and an adversary (seq jumps, replays, restarted sessions) against
# the controller's LiveSequence and the plant's CommandGate (seq_stream_fuzz.cpp).
arm_fuzz_harness(seq_streams SOURCES seq_stream_fuzz.cpp LIBS arm_plant_gate arm_sender_seq_memory)

# Writes the starting corpus (valid encoded messages, a short log, the shipped robot and scenario
# files) into a directory: fuzz_corpus_gen tests/fuzz/corpus
add_executable(fuzz_corpus_gen corpus_gen.cpp)
target_link_libraries(fuzz_corpus_gen PRIVATE arm_messages PkgConfig::LCM)
target_compile_definitions(fuzz_corpus_gen PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")

if(ARM_LIBFUZZER AND NOT ARM_FUZZ)
  # Coverage for the code the quick harnesses drive, so that libFuzzer's search is guided inside
  # it (in this tree the rest of the build has none; the sanitizers' runtime gives the coverage
  # hooks a default for the test programs that link these libraries too).
  set(ARM_FUZZ_COVERED arm_fuzz_paths arm_fuzz_armlog arm_plant_gate arm_plant_command_fields
                       arm_sender_seq_memory)
  foreach(lib ${ARM_FUZZ_COVERED})
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
  # The short fuzz run (CI, in the sanitized suite): fuzzes each message harness that needs no
  # robot model, and seq_streams, for 2 s with this tree's binaries.
  add_test(NAME fuzz_short_run_of_message_harnesses_finds_nothing
           COMMAND ${PROJECT_SOURCE_DIR}/tools/fuzz.sh --quick --seconds 2
                   --prebuilt ${CMAKE_BINARY_DIR})
  set_tests_properties(fuzz_short_run_of_message_harnesses_finds_nothing
                       PROPERTIES TIMEOUT 600 COST 200)
endif()

if(NOT ARM_FUZZ)
  # Packets whose length does not match the message, and the loaders' error messages.
  arm_add_test(fuzz_bad_input_test SOURCES bad_input_test.cpp
               LIBS arm_fuzz_model_paths arm_scenario arm_model)
  target_include_directories(fuzz_bad_input_test PRIVATE ${PROJECT_SOURCE_DIR}/controller/node)
  target_compile_definitions(fuzz_bad_input_test PRIVATE ARM_FUZZ_CORPUS="${ARM_FUZZ_CORPUS}")
endif()
