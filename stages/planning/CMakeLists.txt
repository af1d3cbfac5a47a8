# Joint-space motion planning (OMPL) for issue 6: the planner, given a state check.
cellmap_library(planning
  SOURCES joint_planner.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS cellmap::pipeline ${OMPL_LIBRARIES})
target_include_directories(cellmap_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
