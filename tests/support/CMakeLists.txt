add_library(cellmap_test_support STATIC test_support.cpp stage_harness.cpp doc_numbers.cpp)
add_library(cellmap::test_support ALIAS cellmap_test_support)
target_include_directories(cellmap_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellmap_test_support PUBLIC cellmap::pipeline GTest::gtest)
target_compile_definitions(cellmap_test_support PUBLIC
  CELLMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CELLMAP_SHARED_DATA="${CELLMAP_SHARED_DATA}")
cellmap_target_options(cellmap_test_support)
