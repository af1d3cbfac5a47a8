# Our collision engine against FCL and brute force on synthetic trees (OctoMap, FCL, no PCL).
cellmap_test(test_collision
  SOURCES
    test_octree_collider.cpp
    collision_test_shapes.cpp
    collision_verdicts.cpp
    ../multimap/multimap_test_trees.cpp
  DEPS cellmap::collision cellmap::multimap)
