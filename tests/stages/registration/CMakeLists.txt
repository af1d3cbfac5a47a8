# Registration between passes: known pose errors on the shipped scan and a small synthetic scene.
cellmap_test(test_registration
  SOURCES registration_test_scans.cpp test_pass_registration.cpp test_registration_stages.cpp
  DEPS cellmap::registration cellmap::profiles cellmap::simulator GTest::gmock)
