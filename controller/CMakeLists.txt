# The control-law library: one interface, Koditschek (1987)'s laws one file each, a registry by name.
# Eigen, the model library and the objective library in its interface; no bus, no plant.
add_library(arm_controller
  src/control_law.cpp
  src/registry.cpp
  src/law_support.cpp
  src/open_loop_impulse.cpp
  src/pd_setpoint.cpp
  src/pd_gravity.cpp
  src/pole_placement.cpp
  src/computed_torque.cpp
  src/inverse_dynamics_pd.cpp
  src/pd_tracking.cpp
  src/tracking_envelope.cpp
  src/reference_trajectory.cpp
  src/pendulum_pd_bound.cpp
  src/lyapunov_monitor.cpp
  src/certificate.cpp
  src/inertia_square_root.cpp
  src/resolved_acceleration.cpp
  src/gradient_law.cpp
  src/stall_detector.cpp
  src/certificate_guard.cpp
  src/adaptive_support.cpp
  src/mrac_1dof.cpp
  src/adaptive_gravity_pd.cpp
  src/adaptive_computed_torque.cpp
  src/craig_hsu_sastry.cpp
  src/slotine_li.cpp
  src/tomei_adaptive_pd.cpp
)
target_include_directories(arm_controller PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:include> PRIVATE src)
target_link_libraries(arm_controller PUBLIC arm_model arm_task PRIVATE fmt::fmt)
set_target_properties(arm_controller PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Loading control-law plugins (plugin.hpp, plugin_loader.hpp): dlopen into a registry.
add_library(arm_controller_plugins src/plugin_loader.cpp)
target_link_libraries(arm_controller_plugins PUBLIC arm_controller PRIVATE fmt::fmt ${CMAKE_DL_LIBS})
# A law's name and gains, and the certificate guard, read from YAML (gains_reading.hpp): the
# controller's and the planner's configuration readers share it.
add_library(arm_controller_yaml src/gains_reading.cpp)
target_link_libraries(arm_controller_yaml PUBLIC arm_controller arm_model yaml-cpp fmt::fmt
                      PRIVATE arm_controller_plugins)
# The conformance checks every law must pass (conformance.hpp): the conformance suite and
# arm-law-check run them. The plant library closes the loop in process.
add_library(arm_law_conformance src/closed_loop.cpp src/conformance.cpp src/conformance_support.cpp
            src/conformance_checks.cpp src/conformance_closed_loop.cpp)
target_include_directories(arm_law_conformance PRIVATE src)
target_link_libraries(arm_law_conformance PUBLIC arm_controller arm_plant PRIVATE fmt::fmt)
add_subdirectory(node)
