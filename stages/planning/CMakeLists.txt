# Joint-space motion planning (OMPL) for issue 6: the planner, given a state check; and planning a
# robot along a process path against a map (robot model, our collision query).
cellmap_library(planning
  SOURCES joint_planner.cpp process_planner.cpp
  PUBLIC_DEPS Eigen3::Eigen cellmap::robot cellmap::collision cellmap::check
  PRIVATE_DEPS cellmap::pipeline ${OMPL_LIBRARIES})
target_include_directories(cellmap_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
