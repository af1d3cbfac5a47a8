# Our collision engine against FCL and brute force on synthetic trees (OctoMap, FCL, no PCL).
cellmap_test(test_collision
  SOURCES
    test_octree_collider.cpp
    collision_test_shapes.cpp
    collision_verdicts.cpp
    ../multimap/multimap_test_trees.cpp
  DEPS cellmap::collision cellmap::multimap)

# The same on real maps: box_on_pallet built from the shipped recording (profiles, filtering and
# mapping, so PCL), its Multimaps, and the OctoMap sample maps in ../shared/data (skipped there).
cellmap_test(test_collision_maps
  SOURCES
    test_collision_maps.cpp
    test_fcl_broadphase.cpp
    collision_test_maps.cpp
    collision_test_shapes.cpp
    collision_verdicts.cpp
  DEPS cellmap::collision cellmap::multimap cellmap::mapping cellmap::profiles cellmap::filtering)

# The safety property over real-robot states (cellmap_arm; the KUKA and ABB of ../shared/data,
# skipped there): box_on_pallet and the OctoMap sample maps, every Multimap.
cellmap_test(test_collision_robots
  SOURCES
    test_collision_robots.cpp
    collision_test_maps.cpp
    robot_workloads.cpp
    ../robot/robot_fixtures.cpp
  DEPS cellmap::collision cellmap::multimap cellmap::mapping cellmap::profiles cellmap::filtering
    cellmap::robot yaml-cpp)

# Conservative at contact: every robot shape touching a voxel, every pair of them touching.
cellmap_test(test_collision_contact
  SOURCES test_contact.cpp robot_workloads.cpp ../robot/robot_fixtures.cpp
  DEPS cellmap::collision cellmap::robot yaml-cpp)
