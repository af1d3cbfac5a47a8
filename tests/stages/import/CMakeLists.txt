# The vendor-format importers: files the tests write in each format, the real SICK height maps
# and RobCalibrator sphere profiles, pose logs, and the error paths.
cellmap_test(test_import
  SOURCES
    test_import_errors.cpp
    test_import_formats.cpp
    test_import_real.cpp
    test_poses_io.cpp
  DEPS cellmap::import opencv_core opencv_imgcodecs)
target_include_directories(test_import SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
