cellmap_test(test_filtering
  SOURCES test_filtering.cpp
  DEPS cellmap::filtering pcl_io pcl_common)
target_include_directories(test_filtering SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
