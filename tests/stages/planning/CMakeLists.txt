# Joint-space planning: OMPL's planners through our interface on small problems with known answers.
cellmap_test(test_planning
  SOURCES test_joint_planner.cpp
  DEPS cellmap::planning)
