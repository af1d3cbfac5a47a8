# Point filters on the SensorCloud: crop box (plain code) and voxel grid (pcl::VoxelGrid, private).
cellmap_library(filtering
  SOURCES
    crop_box.cpp
    voxel_grid.cpp
    filtering_stages.cpp
  PUBLIC_DEPS cellmap::pipeline
  PRIVATE_DEPS pcl_filters pcl_common)
target_include_directories(cellmap_filtering SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
