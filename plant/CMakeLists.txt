# The plant library: a pure step of the simulated arm (Bullet inside, no bus).
add_library(arm_plant
  src/plant.cpp
  src/bullet_arm.cpp
  src/bullet_tree_dynamics.cpp
  src/contact_world.cpp
  src/plant_options.cpp
  src/fallback.cpp
)
target_include_directories(arm_plant PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:include> PRIVATE src)
# Debian ships Bullet twice; the -float64 libraries are the double-precision build, and every
# file that includes a Bullet header must define BT_USE_DOUBLE_PRECISION to match them.
# The InverseDynamics libraries (M(q) by Bullet's CRBA) come without their headers in Debian;
# third_party/bullet3_inverse_dynamics holds Bullet 3.24's (see its README). Their idScalar is
# btScalar, so BT_USE_DOUBLE_PRECISION makes it the double of the -float64 libraries.
target_include_directories(arm_plant SYSTEM PRIVATE /usr/include/bullet
  ${PROJECT_SOURCE_DIR}/third_party/bullet3_inverse_dynamics)
target_compile_definitions(arm_plant PRIVATE BT_USE_DOUBLE_PRECISION)
target_link_libraries(arm_plant PUBLIC arm_model PRIVATE arm_bullet_shape fmt::fmt yaml-cpp
  BulletInverseDynamicsUtils-float64 BulletInverseDynamics-float64
  BulletDynamics-float64 BulletCollision-float64 LinearMath-float64 Bullet3Common-float64)
add_subdirectory(node)
