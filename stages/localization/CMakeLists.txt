# Part localization: the CAD model (cellmap::io; openings closed with PCL's qhull hull and
# Embree rays), point-to-plane ICP and GICP (own kd-tree).
cellmap_library(localization
  SOURCES
    model.cpp
    icp.cpp
    alignment_support.cpp
    gicp.cpp
    scene_prep.cpp
    global.cpp
  PUBLIC_DEPS cellmap::core
  PRIVATE_DEPS cellmap::io embree pcl_common pcl_surface pcl_kdtree pcl_search
    pcl_features pcl_registration pcl_segmentation pcl_sample_consensus)
target_include_directories(cellmap_localization SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
