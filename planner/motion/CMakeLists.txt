# The joint-space motion-planning library: Bullet collision checking of the
# model's link shapes, OMPL planners by name, path simplification, inverse kinematics and a
# time parameterization within velocity and acceleration limits. Pure: no bus.
find_package(ompl REQUIRED)
find_package(Boost REQUIRED COMPONENTS serialization filesystem system)

add_library(arm_motion
  src/collision_checker.cpp
  src/ik.cpp
  src/time_parameterization.cpp
  src/planner_registry.cpp
  src/ompl_support.cpp
  src/motion_planner.cpp
)
# The objectives library gives the Obstacle struct and the GoalKind codes.
target_include_directories(arm_motion PUBLIC include PRIVATE src)
# OMPL (Debian libompl-dev 1.5.2) appears in ompl_support.hpp; its headers are SYSTEM so their
# warnings do not count. Its pkg-config file adds -std=c++14 and a broken -L, so the CMake
# package's variables are used instead.
target_include_directories(arm_motion SYSTEM PUBLIC ${OMPL_INCLUDE_DIR})
# Debian ships Bullet twice; the -float64 libraries are the double-precision build, and every
# file that includes a Bullet header must define BT_USE_DOUBLE_PRECISION to match them. Bullet
# stays inside (collision_checker.cpp); no Bullet type is in a public header. The link shapes
# (primitives and mesh hulls) are built by arm_bullet_shape (model/bullet).
target_include_directories(arm_motion SYSTEM PRIVATE /usr/include/bullet)
target_compile_definitions(arm_motion PRIVATE BT_USE_DOUBLE_PRECISION)
target_link_libraries(arm_motion PUBLIC arm_model arm_task ${OMPL_LIBRARIES} Boost::serialization
                      Boost::filesystem Boost::system
                      PRIVATE fmt::fmt arm_bullet_shape BulletCollision-float64 LinearMath-float64)
set_target_properties(arm_motion PROPERTIES POSITION_INDEPENDENT_CODE ON)
