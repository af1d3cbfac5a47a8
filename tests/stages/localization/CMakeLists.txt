# Localization core: model loading and sampling, ICP on a synthetic part and the real bunny scans.
cellmap_test(test_localization
  SOURCES test_model.cpp test_icp.cpp test_scene_prep.cpp test_global.cpp
    test_gicp.cpp
  DEPS cellmap::localization)
