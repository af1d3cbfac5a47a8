# Part localization: the CAD model (Assimp, private) and point-to-plane ICP (PCL kd-tree, private).
cellmap_library(localization
  SOURCES
    model.cpp
    icp.cpp
  PUBLIC_DEPS cellmap::core
  PRIVATE_DEPS assimp::assimp pcl_common pcl_kdtree pcl_search)
target_include_directories(cellmap_localization SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
