# Reading a recorded scan: dataset.yaml, and the passes into a world-frame SensorCloud. PCDs and
# PLYs are read by cellmap::io: no PCL here.
cellmap_library(profiles
  SOURCES
    cloud_pass.cpp
    dataset.cpp
    load.cpp
    point_file.cpp
    ray_check.cpp
    profiles_stages.cpp
  PUBLIC_DEPS cellmap::pipeline
  PRIVATE_DEPS cellmap::io)
