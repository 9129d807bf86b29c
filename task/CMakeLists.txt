# The objective-function library (task encoding, Koditschek (1987), sec. 4.1): pure, no bus.
add_library(arm_task
  src/obstacle.cpp
  src/control_points.cpp
  src/objective.cpp
  src/terms_task.cpp
  src/terms_obstacle.cpp
  src/terms_joint.cpp
  src/evaluate.cpp
  src/navigation.cpp
)
target_include_directories(arm_task PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:include> PRIVATE src)
target_link_libraries(arm_task PUBLIC arm_model PRIVATE fmt::fmt)
set_target_properties(arm_task PROPERTIES POSITION_INDEPENDENT_CODE ON)
