# Helper logic of the bus benchmarks (bench/bus_stats.hpp: percentiles, result lines). Included
# from tests/CMakeLists.txt (include(bench_support/CMakeLists.txt)); no timing is tested here.
arm_add_test(bench_bus_stats_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/bus_stats_test.cpp)
target_include_directories(bench_bus_stats_test PRIVATE ${PROJECT_SOURCE_DIR}/bench)
