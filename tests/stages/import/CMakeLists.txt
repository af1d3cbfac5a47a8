# The vendor-format importers: files the tests write in each format, the real SICK height maps
# and RobCalibrator sphere profiles, pose logs, and the error paths.
cellmap_test(test_import
  SOURCES
    test_import_cloud.cpp
    test_import_errors.cpp
    test_import_formats.cpp
    test_import_limits.cpp
    test_import_real.cpp
    test_laser_images.cpp
    test_laser_line.cpp
    test_poses_io.cpp
  DEPS cellmap::import opencv_core opencv_imgcodecs opencv_imgproc)
target_include_directories(test_import SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The command line: a malformed input is one message and a non-zero exit; a real export imports.
set(import_exe $<TARGET_FILE:cellmap>)
add_test(NAME cli.import_missing_input COMMAND ${import_exe} import xz-csv
  ${PROJECT_BINARY_DIR}/no_such_scan.csv -o ${PROJECT_BINARY_DIR}/import_missing --row-pitch 1)
set_tests_properties(cli.import_missing_input PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.import_missing_input_message COMMAND ${import_exe} import xz-csv
  ${PROJECT_BINARY_DIR}/no_such_scan.csv -o ${PROJECT_BINARY_DIR}/import_missing --row-pitch 1)
set_tests_properties(cli.import_missing_input_message PROPERTIES
  PASS_REGULAR_EXPRESSION "error file does not exist \\(.*no_such_scan.csv\\)")
if(EXISTS ${CELLMAP_SHARED_DATA}/sick_heightmaps)
  add_test(NAME cli.import_sick_strip COMMAND ${import_exe} import sick-json
    ${CELLMAP_SHARED_DATA}/sick_heightmaps/StripGroove_image_9.json
    -o ${PROJECT_BINARY_DIR}/import_strip --force)
  set_tests_properties(cli.import_sick_strip PROPERTIES
    PASS_REGULAR_EXPRESSION "imported 1 pass\\(es\\), 550 profiles, 226177 of 356400 points valid")
endif()
if(EXISTS ${CELLMAP_SHARED_DATA}/etna_lasercam_calib)
  # Calibrate the etna camera from its 8 checkerboard frames and import them with it.
  set(etna_frames)
  foreach(i 1 2 3 4 5 6 7 8)
    list(APPEND etna_frames ${CELLMAP_SHARED_DATA}/etna_lasercam_calib/calib1/frame000${i}.png)
  endforeach()
  add_test(NAME cli.import_laser_images_etna COMMAND ${import_exe} import laser-images
    ${etna_frames} --calibrate ${PROJECT_BINARY_DIR}/etna_calib1_calibration
    -o ${PROJECT_BINARY_DIR}/import_etna_calib1 --force)
  set_tests_properties(cli.import_laser_images_etna PROPERTIES
    PASS_REGULAR_EXPRESSION "hand-eye T_flange_camera.*imported 1 pass\\(es\\), 8 profiles")
endif()

# `cellmap import cloud` as a user runs it: the default run's cloud.pcd imported back and mapped
# again (the same OctoMap), the openlmd cloud (../shared/data; skipped where absent), --origin.
cellmap_test(test_import_cloud_cli SOURCES test_import_cloud_cli.cpp
  DEPS cellmap::mapping nlohmann_json::nlohmann_json)
target_compile_definitions(test_import_cloud_cli PRIVATE CELLMAP_EXE="$<TARGET_FILE:cellmap>")
add_dependencies(test_import_cloud_cli cellmap)
