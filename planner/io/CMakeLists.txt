# Objectives in and out: task_objective_t <-> arm::task::Objective (with the count check
# receivers run before decoding) and objective files (YAML). No lcm::LCM: the nodes publish.
add_library(arm_planner_io src/objective_wire.cpp src/objective_file.cpp src/request_objective.cpp)
target_include_directories(arm_planner_io PUBLIC include)
target_link_libraries(arm_planner_io PUBLIC arm_task arm_messages PUBLIC yaml-cpp PRIVATE fmt::fmt)
