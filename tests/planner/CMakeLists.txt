# Planner tests: objectives (finite differences, navigation functions) and motion planning.
foreach(part objectives motion)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/${part}/CMakeLists.txt)
    include(${CMAKE_CURRENT_LIST_DIR}/${part}/CMakeLists.txt)
  endif()
endforeach()
