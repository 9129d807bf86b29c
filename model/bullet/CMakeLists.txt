# arm_bullet_shape: a model::Shape (a primitive or a convex hull) as a Bullet collision shape, the
# one conversion that the planner's collision checker (and the plant) use. Apart from arm_model so
# that the model library stays free of Bullet. Debian ships Bullet twice; the -float64 libraries
# are the double-precision build, and every file that includes a Bullet header must define
# BT_USE_DOUBLE_PRECISION to match them: the definition and the include folder are PUBLIC here.
add_library(arm_bullet_shape src/bullet_shape.cpp)
target_include_directories(arm_bullet_shape PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                  $<INSTALL_INTERFACE:include>)
target_include_directories(arm_bullet_shape SYSTEM PUBLIC /usr/include/bullet)
target_compile_definitions(arm_bullet_shape PUBLIC BT_USE_DOUBLE_PRECISION)
target_link_libraries(arm_bullet_shape PUBLIC arm_model BulletCollision-float64 LinearMath-float64)
set_target_properties(arm_bullet_shape PROPERTIES POSITION_INDEPENDENT_CODE ON)
