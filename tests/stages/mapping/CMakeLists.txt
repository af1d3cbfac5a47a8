cellmap_test(test_mapping
  SOURCES test_mapping.cpp
  DEPS cellmap::mapping)
