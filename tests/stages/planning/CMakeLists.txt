# Joint-space planning: OMPL's planners through our interface on small problems with known answers.
cellmap_test(test_planning
  SOURCES test_joint_planner.cpp
  DEPS cellmap::planning)

# Planning cellmap_arm along test case 1 on a small map made in the test and its Multimap, every
# returned path re-checked densely on the full map (robot model, collision, multimap; no PCL).
cellmap_test(test_process_planner
  SOURCES test_process_planner.cpp
  DEPS cellmap::planning cellmap::multimap cellmap::pipeline)
