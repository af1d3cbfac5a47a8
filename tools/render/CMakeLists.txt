# The picture of an octree coloured by voxel size (the paper's Fig. 3), for `cellmap render`.
# OpenCV draws and writes the PNG; it stays out of the public header.
cellmap_library(render
  SOURCES render.cpp
  PUBLIC_DEPS cellmap::core cellmap::collision_shapes octomap octomath
  PRIVATE_DEPS cellmap::pipeline opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(cellmap_render SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
