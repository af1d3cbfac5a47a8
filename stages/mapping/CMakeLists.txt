# OctoMap building, statistics and reading. The public headers expose octomap::OcTree.
cellmap_library(mapping
  SOURCES
    octomap_insert.cpp
    scan_update.cpp
    tiled_insert.cpp
    tile_tree.cpp
    tile_owners.cpp
    rank_insert.cpp
    tile_folder.cpp
    endpoint_insert.cpp
    octree_compare.cpp
    octree_stats.cpp
    octree_io.cpp
    mapping_stages.cpp
  PUBLIC_DEPS cellmap::pipeline octomap octomath
  PRIVATE_DEPS Threads::Threads cellmap::mpi)
