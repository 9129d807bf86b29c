# The planner: objective functions (task encoding, Koditschek (1987), sec. 4), OMPL motion planning, the
# bus conversions and the arm-planner node. Libraries are pure (no LCM) except wire and node.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/objectives/CMakeLists.txt)
  add_subdirectory(objectives)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/motion/CMakeLists.txt)
  add_subdirectory(motion)
endif()
add_subdirectory(io)
