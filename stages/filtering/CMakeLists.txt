# Point filters on the SensorCloud: crop box and profile spikes (plain code); voxel grid and outlier
# removal (PCL, private).
cellmap_library(filtering
  SOURCES
    crop_box.cpp
    voxel_grid.cpp
    outlier_removal.cpp
    profile_spikes.cpp
    filtering_stages.cpp
  PUBLIC_DEPS cellmap::pipeline
  PRIVATE_DEPS pcl_filters pcl_kdtree pcl_search pcl_common)
target_include_directories(cellmap_filtering SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
