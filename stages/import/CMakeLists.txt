# Vendor-format importers: a sensor's export -> a dataset folder (datasets/README.md). cellmap
# checks every file itself first (image headers, counts, sizes); OpenCV then decodes the checked
# image bytes, finds laser stripes and checkerboards; PCL (private) writes the organized PCDs.
cellmap_library(import
  SOURCES
    cloud_import.cpp
    dataset_folder.cpp
    gocator_csv.cpp
    image_file.cpp
    import.cpp
    json_file.cpp
    laser_images.cpp
    laser_line.cpp
    poses_io.cpp
    range_image.cpp
    recording.cpp
    robot_profiles.cpp
    sick_json.cpp
    text_table.cpp
    xz_csv.cpp
  PUBLIC_DEPS cellmap::profiles cellmap::pipeline Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS cellmap::io opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d pcl_io
    pcl_common yaml-cpp)
target_include_directories(cellmap_import SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
