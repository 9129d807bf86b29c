cmake_minimum_required(VERSION 3.22)
project(lyapunov_arm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ARM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ARM_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(ARM_WERROR "Treat compiler warnings as errors" OFF)
set(ARM_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
option(ARM_FUZZ "Build tests/fuzz as libFuzzer harnesses (clang; instruments the whole build)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(ARM_WERROR)
  add_compile_options(-Werror)
endif()
if(ARM_SANITIZE)
  add_compile_options(-fsanitize=${ARM_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${ARM_SANITIZE})
  # Clang (tools/sanitize.sh): UBSan leaves the code defined in Eigen's headers alone, which
  # halves the build (tools/ubsan_ignore.txt says why that loses little).
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND ARM_SANITIZE MATCHES "undefined")
    add_compile_options(-fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/tools/ubsan_ignore.txt)
  endif()
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC's flow analysis sees the sanitizers' instrumentation and reports maybe-uninitialized in
    # libstdc++'s std::function/std::regex that the normal build does not (a false positive).
    add_compile_options(-Wno-maybe-uninitialized)
    # GCC 12's -fsanitize=vptr breaks LCM 1.3.1's member-function dispatch
    # (LCMMHUntypedSubscription::cb_func): the handler gets a garbage `this` and the program
    # crashes, in a 20-line program with one memq:// subscription as in every node test (its
    # output is right with -fno-sanitize=vptr, with clang's sanitizers and without any). The
    # rest of UBSan stays on.
    if(ARM_SANITIZE MATCHES "undefined")
      add_compile_options(-fno-sanitize=vptr)
    endif()
  endif()
endif()
if(ARM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ARM_FUZZ=ON needs clang: -DCMAKE_CXX_COMPILER=clang++ (see tools/fuzz.sh)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# lld links the ~200 test and tool programs two to three times faster than GNU ld (the GCC build
# and the sanitized clang build alike); without it the default linker is used.
option(ARM_USE_LLD "Link with lld when the compiler accepts -fuse-ld=lld" ON)
if(ARM_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" ARM_LINKER_LLD_WORKS)
  if(ARM_LINKER_LLD_WORKS)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

# Code whose speed nothing depends on (the test programs, tests/, and the tools' command-line
# mains) is optimized at -O1 in a Release build: GCC spends much of its -O3 time inlining and
# vectorizing GoogleTest's and CLI11's templates, which run once. The libraries they call keep
# -O3. (Later -O flags win, so a target's options override CMAKE_CXX_FLAGS_RELEASE.)
set(ARM_COLD_CODE_OPTIONS $<$<CONFIG:Release>:-O1>)

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(urdfdom REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)

# Where shipped robots and scenarios live; tools fall back to it when no path is given.
set(ARM_SHARE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/launch")

add_subdirectory(messages)
add_subdirectory(model)
add_subdirectory(config)
add_subdirectory(task)
add_subdirectory(plant)
add_subdirectory(planner)
add_subdirectory(controller)
add_subdirectory(launch/scenario)
add_subdirectory(tools)

if(ARM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ARM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Install: libraries with a CMake package config (find_package(lyapunov_arm)), their headers and
# the generated message headers, the tools, the shipped robots and scenarios and the viewer's
# page. Installed tools find their data under <prefix>/share/lyapunov-arm
# (arm::model::installed_share_dir), not in this source tree.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(ARM_INSTALL_SHARE_DIR "${CMAKE_INSTALL_DATADIR}/lyapunov-arm")
set(ARM_INSTALL_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/lyapunov_arm")
install(TARGETS arm_model arm_bullet_shape arm_task arm_controller arm_controller_plugins
                arm_law_conformance arm_plant arm_messages arm_node_support
        EXPORT lyapunov_arm_targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(_dir model model/bullet controller task plant messages)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(DIRECTORY ${PROJECT_BINARY_DIR}/messages/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT lyapunov_arm_targets NAMESPACE lyapunov_arm:: FILE lyapunov_armTargets.cmake
        DESTINATION ${ARM_INSTALL_CMAKE_DIR})
configure_package_config_file(tools/cmake/lyapunov_armConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/lyapunov_armConfig.cmake
                              INSTALL_DESTINATION ${ARM_INSTALL_CMAKE_DIR}
                              PATH_VARS ARM_INSTALL_SHARE_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/lyapunov_armConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/lyapunov_armConfig.cmake
              ${PROJECT_BINARY_DIR}/lyapunov_armConfigVersion.cmake
        DESTINATION ${ARM_INSTALL_CMAKE_DIR})
install(TARGETS arm-plant arm-controller arm-planner arm-sim arm-scenario armctl armlog arm-logger
                arm-relay arm-viewer arm-model arm-lyapunov arm-law-check arm-directory
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(ARM_PROJECT_VERSION ${PROJECT_VERSION})
configure_file(launch/arm-launch ${PROJECT_BINARY_DIR}/install/arm-launch @ONLY)
install(PROGRAMS ${PROJECT_BINARY_DIR}/install/arm-launch DESTINATION ${CMAKE_INSTALL_BINDIR})
# The launcher's code (launch/arm_launch), which the installed arm-launch finds from its own place.
install(DIRECTORY launch/arm_launch DESTINATION ${ARM_INSTALL_SHARE_DIR}/python
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY launch/robots/ DESTINATION ${ARM_INSTALL_SHARE_DIR}/robots
        PATTERN "*.py" EXCLUDE PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY launch/scenarios/ DESTINATION ${ARM_INSTALL_SHARE_DIR}/scenarios)
install(DIRECTORY tools/arm_viewer/web/ DESTINATION ${ARM_INSTALL_SHARE_DIR}/viewer/web)
install(DIRECTORY tools/arm_viewer/node_modules/three tools/arm_viewer/node_modules/uplot
        DESTINATION ${ARM_INSTALL_SHARE_DIR}/viewer/node_modules OPTIONAL)
