# The robot model library: Eigen in its interface; urdfdom (and tinyxml, the XML parser it uses),
# assimp (URDF <mesh> files: Debian libassimp-dev), Qhull (the collision meshes' convex hulls:
# libqhull-dev), yaml-cpp and fmt inside. No Bullet: the one
# conversion of a Shape into a Bullet shape is the separate library in bullet/.
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
find_package(assimp REQUIRED)
find_package(Qhull REQUIRED)
add_library(arm_model
  src/model.cpp
  src/data.cpp
  src/kinematics.cpp
  src/dynamics.cpp
  src/parameters.cpp
  src/urdf_loader.cpp
  src/dh_loader.cpp
  src/robot_file.cpp
  src/mesh.cpp
)
target_include_directories(arm_model PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:include> PRIVATE src)
target_link_libraries(arm_model PUBLIC Eigen3::Eigen PRIVATE yaml-cpp fmt::fmt urdfdom::urdfdom_model
                      PkgConfig::TINYXML assimp::assimp Qhull::qhull_r)
target_compile_definitions(arm_model PRIVATE ARM_SHARE_DIR="${ARM_SHARE_DIR}")
set_target_properties(arm_model PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_subdirectory(bullet)
