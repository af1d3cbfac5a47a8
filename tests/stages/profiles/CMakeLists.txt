cellmap_test(test_profiles
  SOURCES
    test_cloud_pass.cpp
    test_dataset.cpp
    test_load.cpp
    test_point_file.cpp
    test_profiles_stages.cpp
    test_point_file_ply.cpp
  DEPS cellmap::profiles cellmap::export GTest::gmock pcl_io pcl_common)
target_include_directories(test_profiles SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
