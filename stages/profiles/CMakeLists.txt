# Reading a recorded scan: dataset.yaml, and the passes into a world-frame SensorCloud. PCDs are
# read by cellmap::io; PCL (PLY reading) stays private: the public headers speak SensorCloud.
cellmap_library(profiles
  SOURCES
    dataset.cpp
    load.cpp
    point_file.cpp
    profiles_stages.cpp
  PUBLIC_DEPS cellmap::pipeline
  PRIVATE_DEPS cellmap::io pcl_io pcl_common)
target_include_directories(cellmap_profiles SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
