# The scan simulator: scenes of meshes, a line-laser triangulation sensor cast with Embree, robot
# sweeps, and the dataset writer. Used by `cellmap simulate` and the tests.
cellmap_library(simulator
  SOURCES
    dataset_writer.cpp
    line_laser_sensor.cpp
    mesh.cpp
    mesh_gen.cpp
    robot_pass.cpp
    scene.cpp
    scene_config.cpp
    simulate.cpp
  PUBLIC_DEPS cellmap::pipeline
  PRIVATE_DEPS embree cellmap::io pcl_io pcl_common Threads::Threads)
target_include_directories(cellmap_simulator SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
