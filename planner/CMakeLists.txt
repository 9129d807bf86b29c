# The planner: OMPL motion planning, the bus conversions of objectives and plans, and the
# arm-planner node (the objective functions are task/). Libraries are pure (no LCM) except wire
# and node.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/motion/CMakeLists.txt)
  add_subdirectory(motion)
endif()
add_subdirectory(io)
