# The renderer: sizes and colours, painter's order, the path on top, the legend, errors, real maps.
# OpenCV only to read the written PNG back.
cellmap_test(test_render
  SOURCES test_render.cpp
  DEPS cellmap::render opencv_core opencv_imgcodecs)
target_include_directories(test_render SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
