# The fault tests of docs/safety.md: one per promise, each in two network namespaces it creates and
# always removes (plant in A, controller in B, arm-relay between them), checked from lcm logs by
# safety_check. Added from tests/CMakeLists.txt (add_subdirectory(safety)). Labels: safety
# (ctest -L safety) and wallclock (tests/CMakeLists.txt). The SIGKILL test and the large-trajectory
# test (arm-planner too, 3.8 MB messages) are the longest; docs/testing-results.md records the
# suite's times.
add_executable(safety_check safety_check.cpp)
target_link_libraries(safety_check PRIVATE arm_messages arm_log_reader fmt::fmt)
# (the same GCC 12 -O3 false positive inside lcm_coretypes.h as tests/armlog's log maker)
target_compile_options(safety_check PRIVATE -Wno-array-bounds)

# The forger of the forged-state and forged-command tests: unsigned arm_state_t with a plant's
# session and any seq; unsigned copies of a sniffed arm_command_t with the seq moved up.
add_executable(safety_forge safety_forge.cpp)
target_link_libraries(safety_forge PRIVATE arm_messages fmt::fmt)
target_compile_options(safety_forge PRIVATE -Wno-array-bounds)

# the witness of the large-trajectory test (reads both sides' logs).
add_executable(large_trajectory_check large_trajectory_check.cpp)
target_link_libraries(large_trajectory_check PRIVATE arm_messages arm_log_reader fmt::fmt)
target_compile_options(large_trajectory_check PRIVATE -Wno-array-bounds)

set(_safety_tests
    state_loss_stops_commanding
    command_loss_fallback_rearm
    controller_sigkill_50_times_fallback_until_rearm
    late_duplicate_reordered_never_applied_out_of_order
    restarted_sessions_and_start_guard
    ten_percent_loss_stays_stable
    large_trajectory_resend_under_datagram_loss)
foreach(t IN LISTS _safety_tests)
  add_test(NAME safety_${t} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(safety_${t} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                       LABELS "safety;wallclock")
endforeach()
# Hostile input: a forged state or command far ahead, late commands (promises 6, 8 and 7 of
# docs/safety.md), a dead controller's commands replayed to a plant restarted with the same id
# (promise 4).
foreach(t forged_state_far_ahead_does_not_lock_out forged_command_far_ahead_does_not_lock_out
          late_commands_refused_by_max_command_age
          plant_restarted_with_same_sender_id_refuses_logged_commands)
  add_test(NAME safety_${t} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(safety_${t} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                                              LABELS "safety;wallclock")
endforeach()
# Its 3.8 MB re-sends every 0.1 s load both cores; alone, it cannot slow the other realtime
# safety tests (the SIGKILL test's hand-over race was seen once beside it under CI's load).
set_tests_properties(safety_large_trajectory_resend_under_datagram_loss PROPERTIES RUN_SERIAL TRUE)

# The certificate guard stops the swing that 200 ms of command delay causes (two 3 s realtime
# runs, unguarded and guarded). Wall-clock: it runs the realtime loop.
add_test(NAME safety_guard_stops_delayed_command_swing
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/guard_stops_delayed_command_swing_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(safety_guard_stops_delayed_command_swing PROPERTIES SKIP_RETURN_CODE 77
                     TIMEOUT 120 LABELS wallclock)
