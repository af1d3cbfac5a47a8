# The collision benchmark (not a test): FCL against our octree engine on the full map and its
# Multimaps, the same robot states in one run. It builds the default map with the collision
# tests' map helper and their robot workloads. Run it from a Release build.
add_executable(bench_collision
  bench_collision.cpp
  ${PROJECT_SOURCE_DIR}/tests/stages/collision/collision_test_maps.cpp
  ${PROJECT_SOURCE_DIR}/tests/stages/collision/robot_workloads.cpp
  ${PROJECT_SOURCE_DIR}/tests/stages/robot/robot_fixtures.cpp)
target_link_libraries(bench_collision PRIVATE cellmap::collision cellmap::multimap cellmap::mapping
  cellmap::profiles cellmap::filtering cellmap::robot cellmap::test_support yaml-cpp)
target_compile_definitions(bench_collision PRIVATE CELLMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cellmap_target_options(bench_collision)
