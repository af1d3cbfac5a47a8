# The scan simulator: sensor geometry and shadows, robot passes and clocks, determinism, the
# written dataset, scene YAML errors, and the shipped default dataset.
cellmap_test(test_simulator
  SOURCES
    test_mesh.cpp
    test_sensor.cpp
    test_simulate.cpp
  DEPS cellmap::simulator pcl_io pcl_common)
