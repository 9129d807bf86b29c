# Controller tests; included from tests/CMakeLists.txt (paths relative to this file).
arm_add_test(controller_conformance_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/conformance_test.cpp
             LIBS arm_law_conformance arm_controller arm_model)
arm_add_test(controller_paper_claims_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/paper_claims_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_tracking_envelope_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/tracking_envelope_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_flexible_gain_limit_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/flexible_gain_limit_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_lyapunov_monitor_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/lyapunov_monitor_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_pendulum_pd_bound_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/pendulum_pd_bound_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_reference_trajectory_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/reference_trajectory_test.cpp LIBS arm_controller)
arm_add_test(controller_gradient_law_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/gradient_law_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_stall_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/stall_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_theorem4_puma_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/theorem4_puma_test.cpp
             LIBS arm_test_support arm_controller arm_plant)
arm_add_test(controller_adaptive_laws_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/adaptive_laws_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_controller_switch arm_plant)
arm_add_test(controller_adaptive_gravity_manifold_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/adaptive_gravity_manifold_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_proposition5_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/proposition5_test.cpp
             LIBS arm_test_support arm_controller)
arm_add_test(controller_adaptive_convergence_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/adaptive_convergence_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_tracking_claims_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/tracking_claims_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_task_encoding_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/task_encoding_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_certificate_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/certificate_test.cpp
             LIBS arm_test_closed_loop arm_controller arm_plant)
arm_add_test(controller_certificate_guard_test
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/certificate_guard_test.cpp LIBS arm_controller)
