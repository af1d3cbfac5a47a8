cellmap_test(test_export
  SOURCES test_export.cpp
  DEPS cellmap::export cellmap::mapping pcl_io pcl_common)
target_include_directories(test_export SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
