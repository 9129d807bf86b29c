# An out-of-tree project that uses an installed lyapunov-arm through its package config (the
# install test builds it against a fresh install).
cmake_minimum_required(VERSION 3.16)
project(lyapunov_arm_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(lyapunov_arm 0.1 REQUIRED)
add_executable(pd_gravity_closed_loop pd_gravity_closed_loop.cpp)
target_link_libraries(pd_gravity_closed_loop PRIVATE lyapunov_arm::arm_controller
                      lyapunov_arm::arm_plant)
target_compile_definitions(pd_gravity_closed_loop PRIVATE
                           ROBOTS_DIR="${lyapunov_arm_SHARE_DIR}/robots")
