cellmap_test(test_mapping
  SOURCES test_mapping.cpp test_mapping_stages.cpp test_scan_update.cpp test_octomap_insert.cpp
    test_endpoint_insert.cpp test_octree_io.cpp test_tiled_insert.cpp
    test_tile_tree.cpp test_tile_folder.cpp
  DEPS cellmap::mapping GTest::gmock)
