cellmap_test(test_pipeline
  SOURCES test_config.cpp test_runner.cpp test_geometry.cpp test_atomic_file.cpp
  DEPS cellmap::pipeline GTest::gmock)
