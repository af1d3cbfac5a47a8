# Registration between passes: our ICP and GICP (the localization library), PCL's NDT (private).
cellmap_library(registration
  SOURCES
    pass_registration.cpp
    registration_stages.cpp
  PUBLIC_DEPS cellmap::pipeline
  PRIVATE_DEPS cellmap::localization pcl_registration pcl_filters pcl_kdtree pcl_search pcl_common)
target_include_directories(cellmap_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
