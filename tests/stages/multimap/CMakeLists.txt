# The Multimap's tests link OctoMap and the mapping library (for reading real maps), no PCL.
cellmap_test(test_multimap
  SOURCES
    test_areas.cpp
    test_depth_plan.cpp
    test_multimap.cpp
    test_multimap_real_maps.cpp
    multimap_test_trees.cpp
  DEPS cellmap::multimap cellmap::mapping)

# The stage adapters, through the framework (these link the pipeline and the export stages).
cellmap_test(test_multimap_stages
  SOURCES test_multimap_stages.cpp test_tile_multimap.cpp
  DEPS cellmap::multimap_stage GTest::gmock)
