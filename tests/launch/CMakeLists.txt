# Tests of the scenario files, the launcher and armctl. Included from tests/CMakeLists.txt
# (include(launch/CMakeLists.txt)); paths are given from this file's directory.
# The launcher's tests check what the logger recorded; two of them at once on two cores starved
# lcm-logger, which these tests used before arm-logger (a lockstep run beside another lost 60 % of
# its states in the logger and failed its comparison), so they take turns (RESOURCE_LOCK
# launcher_log); other tests still run beside.
set(_ln ${CMAKE_CURRENT_LIST_DIR})
arm_add_test(scenario_loader_test SOURCES ${_ln}/scenario_loader_test.cpp LIBS arm_scenario)
# Each node's own reading of a scenario file (its --scenario) gives arm-sim's options.
arm_add_test(node_scenario_test SOURCES ${_ln}/node_scenario_test.cpp
             LIBS arm_scenario_nodes arm_controller_scenario arm_planner_scenario arm_plant_scenario)
# The report's certificate summary and expect.certificate checks on an in-process log (~1 s).
arm_add_test(run_report_certificate_test SOURCES ${_ln}/run_report_certificate_test.cpp
             LIBS arm_run_report armlog_log_maker arm_messages fmt::fmt PkgConfig::LCM)
# arm-launch refuses hostile scenario files (a path in name:, a URDF loop, initial_q out of range,
# a key given twice) with exit 2 before any process starts; arm-scenario report reports a damaged
# log (huge length, cut, bad first event) and refuses a directory. (~2 s)
add_test(NAME launch_refuses_hostile_scenarios_test
         COMMAND ${_ln}/launch_refuses_hostile_scenarios_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
add_test(NAME scenario_report_damaged_log_test
         COMMAND ${_ln}/scenario_report_damaged_log_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
# (It starts the launcher, which refuses before any process runs: labelled with the launcher's tests.)
set_tests_properties(launch_refuses_hostile_scenarios_test PROPERTIES LABELS wallclock)

# Every shipped scenario through the launcher in a network namespace (and the flagship over
# memq://), each checked against its expect: section from the log.
add_test(NAME launch_scenarios_netns_test
         COMMAND ${_ln}/launch_scenarios_netns_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(launch_scenarios_netns_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                     RESOURCE_LOCK launcher_log LABELS wallclock)

# armctl on a running (realtime) system: select --at T, and the log shows the swap at T.
add_test(NAME armctl_swap_netns_test
         COMMAND ${_ln}/armctl_swap_netns_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(armctl_swap_netns_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                     RESOURCE_LOCK launcher_log LABELS wallclock)

# expect: recoverable_watchdog_trips on a hand-written log: a trip left by a re-arm is accepted
# (its re-arm refusals and fallback reports not counted), more trips or none left are not.
arm_add_test(run_report_watchdog_trip_test SOURCES ${_ln}/run_report_watchdog_trip_test.cpp
             LIBS arm_run_report arm_scenario arm_messages PkgConfig::LCM)
# The realtime swap check allows for a plant that fell behind real time.
arm_add_test(run_report_swap_lag_test SOURCES ${_ln}/run_report_swap_lag_test.cpp
             LIBS arm_run_report arm_scenario arm_messages PkgConfig::LCM)

# A hand-written log whose LYAPUNOV reports carry lyapunov_report_t version 1's fingerprint
# (before its field citation was renamed) reads in armlog and the run report exactly like the
# same log of the current version.
arm_add_test(lyapunov_version1_log_test SOURCES ${_ln}/lyapunov_version1_log_test.cpp
             LIBS arm_run_report armlog_lib arm_scenario arm_messages PkgConfig::LCM)

# The log's provenance (provenance_t) is its first event; armlog info and the run report print
# it; a damaged one is a malformed message. (~1 s)
arm_add_test(provenance_log_test SOURCES ${_ln}/provenance_log_test.cpp
             LIBS arm_provenance arm_run_report armlog_lib arm_scenario arm_messages
                  nlohmann_json::nlohmann_json PkgConfig::LCM)
# A launcher run's log starts with the provenance, and armlog info, the launcher's summary and
# tools/python/arm_logs show it: --memq (arm-sim writes the log), and --netns (arm-logger
# --scenario) where namespaces can be made (else that half is skipped). (~5 s)
add_test(NAME launch_log_starts_with_provenance_test
         COMMAND ${_ln}/launch_log_starts_with_provenance_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(launch_log_starts_with_provenance_test PROPERTIES TIMEOUT 180
                     RESOURCE_LOCK launcher_log LABELS wallclock)

# A bare URDF as a robot (docs/new-robot.md's example): arm-model and arm-scenario check mark
# it ASSUMED, its scenario passes through arm-launch --memq with ASSUMED in the summary and the
# log's provenance; bad URDFs keep their errors. (~5 s)
add_test(NAME bare_urdf_robot_scenario_passes_memq_test
         COMMAND ${_ln}/bare_urdf_robot_scenario_passes_memq_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(bare_urdf_robot_scenario_passes_memq_test PROPERTIES TIMEOUT 180
                     RESOURCE_LOCK launcher_log LABELS wallclock)

# A robot with mesh links (binary STL behind package://, OBJ relative to the URDF): arm-model
# and the PD + gravity scenario through arm-launch --memq, with the robot file's
# model.package_path and with ROS_PACKAGE_PATH; without either it is refused naming the URI. (~3 s)
add_test(NAME mesh_robot_scenario_passes_memq_test
         COMMAND ${_ln}/mesh_robot_scenario_passes_memq_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(mesh_robot_scenario_passes_memq_test PROPERTIES TIMEOUT 180
                     RESOURCE_LOCK launcher_log LABELS wallclock)

# The supervisor scenario in one process (memq://): hand-overs in order, goal reached.
# The in-process scenario tests share memq_scenario.cpp (a scenario's nodes on one memq:// bus).
arm_add_test(supervisor_scenario_memq_test SOURCES ${_ln}/supervisor_scenario_memq_test.cpp
             ${_ln}/memq_scenario.cpp LIBS arm_scenario_nodes arm_motion)

# The adaptive payload scenario in one process (memq://): estimates on PARAMETER_ESTIMATE, the
# payload event, the error norm rising and falling.
arm_add_test(adaptive_payload_scenario_memq_test SOURCES ${_ln}/adaptive_payload_scenario_memq_test.cpp
             ${_ln}/memq_scenario.cpp LIBS arm_scenario_nodes)

# The certificate guard in one process (memq://): an unmodelled payload violates computed
# torque's certificate, the guard swaps to PD plus gravity, holds the arm, and says why.
arm_add_test(guard_payload_scenario_memq_test SOURCES ${_ln}/guard_payload_scenario_memq_test.cpp
             ${_ln}/memq_scenario.cpp LIBS arm_scenario_nodes)

# Many arms on one bus in one process: 16 two-link arms, each to its own set point,
# and a set point sent to one arm moves no other (bit-identical states).
arm_add_test(fleet_memq_test SOURCES ${_ln}/fleet_memq_test.cpp
             LIBS arm_scenario_nodes arm_bus_requests)

# arm-launch --hosts: the flagship across three host namespaces on a bridge (ttl=1) ends in the
# same state, bit for bit, as in one namespace; every namespace removed. (~10 s)
add_test(NAME launch_hosts_flagship_matches_one_host
         COMMAND ${_ln}/launch_hosts_flagship_matches_one_host_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(launch_hosts_flagship_matches_one_host PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                     RESOURCE_LOCK launcher_log LABELS wallclock)

# arm-launch --arms 4: four arms as separate processes on one bus, each with its own set point,
# reach their own goals; each plant applied only its own controller's commands. (~10 s)
add_test(NAME launch_arms_netns_own_goals_no_crosstalk
         COMMAND ${_ln}/launch_arms_netns_own_goals_no_crosstalk_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(launch_arms_netns_own_goals_no_crosstalk PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                     RESOURCE_LOCK launcher_log LABELS wallclock)

# arm-launch --arms 2, one LCM URL per arm: armctl --arm finds arm 1 from the arm directory and
# reads it alone; arm 1 is not heard on arm 0's URL; the launcher's log and an arm-logger
# --all-arms log hold both arms' channels and the directory, read back by armlog. In one
# namespace, across --hosts 3 (armctl on the controllers' host) and behind --relay (one relay
# per URL; armctl on the controllers' side). (~15 s each)
foreach(_layout one hosts relay)
  if(_layout STREQUAL "one")
    set(_name launch_arms_own_urls_directory_netns)
  else()
    set(_name launch_arms_own_urls_directory_${_layout}_netns)
  endif()
  add_test(NAME ${_name}
           COMMAND ${_ln}/launch_arms_own_urls_directory_netns_test.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR} ${_layout})
  set_tests_properties(${_name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180
                       RESOURCE_LOCK launcher_log LABELS wallclock)
endforeach()

# arm-launch --host-list: three namespaces on a bridge stand in for machines, each started through
# its host-list command (ip netns exec): every process runs where the list says, the run passes
# across the bridge; bad host lists and an unreachable host are refused naming them. (~15 s)
add_test(NAME launch_host_list_netns
         COMMAND ${_ln}/launch_host_list_netns_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(launch_host_list_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180
                     RESOURCE_LOCK launcher_log LABELS wallclock)

# arm-launch --hosts 3, the controller's host's link cut mid-run and restored: the launcher names
# the host that went away, the controller reports STALE, the plant holds on its fallback. (~20 s)
add_test(NAME launch_hosts_link_down_netns
         COMMAND ${_ln}/launch_hosts_link_down_netns_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(launch_hosts_link_down_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180
                     RESOURCE_LOCK launcher_log LABELS wallclock)

# arm-launch --pin split: the plant's and the controller's processes run on the CPUs the launcher
# names (read from /proc while they run) and the scenario still meets its expect:; the refusals
# with --memq and on one CPU. (~3 s)
add_test(NAME launch_pin_split_netns_test
         COMMAND ${_ln}/launch_pin_split_netns_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(launch_pin_split_netns_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                     RESOURCE_LOCK launcher_log LABELS wallclock)

# arm-scenario report --prefix / --set-point on one arm of an arm-sim --arms 2 log (memq://, no
# root): against the arm's own set point it passes, against the scenario's it fails; bad values
# refused. (~1 s)
add_test(NAME scenario_report_prefix_set_point_test
         COMMAND ${_ln}/scenario_report_prefix_set_point_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})

# The flagship with --clock realtime: its scenario events at their scenario time (sim time since
# the plant started), every expectation met; over memq:// (no root) and as separate processes in
# a network namespace (skipped without root). Each runs the flagship's 6 s at wall speed.
add_test(NAME flagship_realtime_memq_test
         COMMAND ${_ln}/flagship_realtime_memq_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(flagship_realtime_memq_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                     RESOURCE_LOCK launcher_log LABELS wallclock)
add_test(NAME flagship_realtime_netns_test
         COMMAND ${_ln}/flagship_realtime_netns_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(flagship_realtime_netns_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                     RESOURCE_LOCK launcher_log LABELS wallclock)
