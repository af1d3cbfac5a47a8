cellmap_test(test_filtering
  SOURCES test_filtering.cpp test_filtering_stages.cpp test_line_laser_filters.cpp
  DEPS cellmap::filtering GTest::gmock pcl_io pcl_common)
target_include_directories(test_filtering SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
