cellmap_test(test_mapping
  SOURCES test_mapping.cpp test_mapping_stages.cpp
  DEPS cellmap::mapping GTest::gmock)
