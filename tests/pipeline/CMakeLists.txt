cellmap_test(test_pipeline
  SOURCES test_config.cpp test_runner.cpp test_geometry.cpp test_atomic_file.cpp test_process_path.cpp
  DEPS cellmap::pipeline GTest::gmock)
