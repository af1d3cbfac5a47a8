# cellmap's own file readers (pipeline/io), checked against what PCL reads on the same files.
cellmap_test(test_io
  SOURCES test_pcd.cpp
  DEPS cellmap::io pcl_io pcl_common)
target_include_directories(test_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
