# A control law of your own, outside the project: a plugin that arm-controller --plugin loads at
# run time (arm/controller/plugin.hpp), built against an installed lyapunov-arm:
#   cmake -S examples/custom_law -B build-law -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-law && ctest --test-dir build-law
cmake_minimum_required(VERSION 3.16)
project(custom_law LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(lyapunov_arm 0.1 REQUIRED)

# The plugin: a module (dlopen only), its law and the entry point. Only the entry point's two
# functions need to be visible.
add_library(bounded_spring_pd MODULE src/bounded_spring_pd.cpp src/plugin.cpp)
target_link_libraries(bounded_spring_pd PRIVATE lyapunov_arm::arm_controller)
set_target_properties(bounded_spring_pd PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                   VISIBILITY_INLINES_HIDDEN ON)

# Its test: the law and the entry point linked in, a closed loop on the plant library.
enable_testing()
add_executable(bounded_spring_pd_test test/bounded_spring_pd_test.cpp src/bounded_spring_pd.cpp
               src/plugin.cpp)
target_include_directories(bounded_spring_pd_test PRIVATE src)
target_link_libraries(bounded_spring_pd_test PRIVATE lyapunov_arm::arm_controller
                      lyapunov_arm::arm_plant)
target_compile_definitions(bounded_spring_pd_test PRIVATE
                           ROBOTS_DIR="${lyapunov_arm_SHARE_DIR}/robots")
add_test(NAME bounded_spring_pd_settles_certified COMMAND bounded_spring_pd_test)
