# Issue 6 section 6: a robot state, and a process path's tool poses (with IK), checked against a
# map (our octree collider, optionally FCL alongside) and against the robot itself. No pipeline.
cellmap_library(check
  SOURCES prepared_robot.cpp state_check.cpp path_check.cpp
  PUBLIC_DEPS cellmap::robot cellmap::collision cellmap::core octomap
  PRIVATE_DEPS cellmap::io fcl)
