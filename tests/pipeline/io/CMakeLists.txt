# cellmap's own file readers (pipeline/io), checked against what PCL reads on the same files
# (PCL's writers, cellmap's export.cloud, the shipped and shared recordings).
cellmap_test(test_io
  SOURCES test_pcd.cpp
  DEPS cellmap::io cellmap::export pcl_io pcl_common)
target_include_directories(test_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
