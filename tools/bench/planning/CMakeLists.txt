# The planning benchmark (not a test): the paper's Table 2 — cellmap_arm planned along both
# box_on_pallet test cases on the full map and its Multimaps M1-M3, every path re-checked on the
# full map. It builds the default map with the collision tests' map helper. Release build only.
add_executable(bench_planning
  bench_planning.cpp
  ${PROJECT_SOURCE_DIR}/tests/stages/collision/collision_test_maps.cpp
  ${PROJECT_SOURCE_DIR}/tests/stages/collision/robot_workloads.cpp
  ${PROJECT_SOURCE_DIR}/tests/stages/robot/robot_fixtures.cpp)
target_link_libraries(bench_planning PRIVATE cellmap::planning cellmap::multimap cellmap::mapping
  cellmap::profiles cellmap::filtering cellmap::collision cellmap::robot cellmap::test_support
  yaml-cpp ${OMPL_LIBRARIES})
target_include_directories(bench_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_compile_definitions(bench_planning PRIVATE CELLMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cellmap_target_options(bench_planning)
