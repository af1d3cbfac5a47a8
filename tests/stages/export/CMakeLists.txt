cellmap_test(test_export
  SOURCES test_export.cpp test_export_stages.cpp
  DEPS cellmap::export cellmap::mapping GTest::gmock pcl_io pcl_common)
target_include_directories(test_export SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
