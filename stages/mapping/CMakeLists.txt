# OctoMap building, statistics and reading. The public headers expose octomap::OcTree.
cellmap_library(mapping
  SOURCES
    octomap_insert.cpp
    octree_stats.cpp
    octree_io.cpp
    mapping_stages.cpp
  PUBLIC_DEPS cellmap::pipeline octomap octomath)
