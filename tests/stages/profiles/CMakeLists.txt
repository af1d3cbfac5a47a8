cellmap_test(test_profiles
  SOURCES
    test_dataset.cpp
    test_load.cpp
  DEPS cellmap::profiles pcl_io pcl_common)
target_include_directories(test_profiles SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
