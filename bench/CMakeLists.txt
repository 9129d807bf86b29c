# Timing of the model library against Orocos KDL, of the plant against MuJoCo, and of the bus
# against raw UDP and memq:// (bench/run.sh builds Release and runs them).
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)

add_executable(model_bench model_bench.cpp)
# kdl_chain.hpp (the Model -> KDL::Chain conversion) is shared with the KDL reference test.
target_include_directories(model_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/model)
target_link_libraries(model_bench PRIVATE arm_model ${orocos_kdl_LIBRARIES} benchmark::benchmark)
target_compile_definitions(model_bench PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")

# MuJoCo 2.2.2 from Debian (libmujoco-dev). Its CMake package cannot be used: mujoco::mujoco
# names /usr/include/libqhull_r/ as an include directory, which libmujoco-dev neither installs
# nor depends on, and CMake refuses imported targets whose include directories are missing.
# The header and the library suffice.
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)

# The plant's step against mj_step on the same arm; mjcf_from_model.cpp writes that arm (it is
# shared with tests/bench/mjcf_from_model_test.cpp, which proves both are the same arm).
add_executable(plant_bench plant_bench.cpp mjcf_from_model.cpp)
target_include_directories(plant_bench PRIVATE ${MUJOCO_INCLUDE_DIR})
target_link_libraries(plant_bench PRIVATE arm_plant arm_controller arm_model ${MUJOCO_LIBRARY}
                      benchmark::benchmark)
target_compile_definitions(plant_bench PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")

# The bus benchmarks (bench/bus_bench.sh runs them in a network namespace): the round trip
# state -> command over LCM against raw UDP sockets, and the lockstep closed loop in one process
# over memq://, the peer of arm-plant + arm-controller over udpm://.
add_executable(bus_roundtrip bus_roundtrip.cpp)
target_link_libraries(bus_roundtrip PRIVATE arm_model arm_messages CLI11::CLI11 fmt::fmt)
add_executable(bus_lockstep_memq bus_lockstep_memq.cpp)
target_link_libraries(bus_lockstep_memq PRIVATE arm_plant_node arm_controller_node arm_plant arm_model
                      CLI11::CLI11 fmt::fmt)

# The motion planner (plan + simplify + time-parameterize) against OMPL's plain SimpleSetup on the
# same 100 reproducible random Panda queries (tests/planner/motion/motion_scene.hpp holds the scene).
add_executable(planner_bench planner_bench.cpp)
target_include_directories(planner_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner/motion)
target_link_libraries(planner_bench PRIVATE arm_motion arm_model benchmark::benchmark)
target_compile_definitions(planner_bench PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")
