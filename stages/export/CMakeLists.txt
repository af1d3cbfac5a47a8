# Writers: point clouds (.pcd/.ply via PCL, private) and octrees (.bt/.ot via OctoMap).
cellmap_library(export
  SOURCES
    cloud_writer.cpp
    octree_writer.cpp
    export_stages.cpp
  PUBLIC_DEPS cellmap::pipeline cellmap::mapping
  PRIVATE_DEPS pcl_io pcl_common)
target_include_directories(cellmap_export SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
