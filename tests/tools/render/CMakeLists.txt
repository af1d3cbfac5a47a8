# The renderer: sizes and colours, painter's order, the path on top, the legend, errors, real maps.
# OpenCV only to read the written PNG back.
cellmap_test(test_render
  SOURCES test_render.cpp
  DEPS cellmap::render opencv_core opencv_imgcodecs)
target_include_directories(test_render SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# `cellmap render --robot` run as a user runs it (the robot drawn, bad input refused).
cellmap_test(test_render_cli
  SOURCES test_render_cli.cpp
  DEPS octomap opencv_core opencv_imgcodecs)
target_include_directories(test_render_cli SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_render_cli PRIVATE CELLMAP_EXE="$<TARGET_FILE:cellmap>")
add_dependencies(test_render_cli cellmap)
