# The small core: errors, geometry, the sensor cloud, units. Eigen only.
cellmap_library(core
  SOURCES error.cpp file_status.cpp geometry.cpp plausibility.cpp sensor_cloud.cpp units.cpp
  PUBLIC_DEPS Eigen3::Eigen)
