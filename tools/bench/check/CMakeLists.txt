# The check benchmark (not a test): `cellmap check --states` run as a child process, as a user
# runs it, on the default map and its Multimap 1, against FCL per link on the same states in the
# same run. Robots come from the collision tests' workloads. Run it from a Release build.
add_executable(bench_check
  bench_check.cpp
  ${PROJECT_SOURCE_DIR}/tests/stages/collision/robot_workloads.cpp
  ${PROJECT_SOURCE_DIR}/tests/stages/robot/robot_fixtures.cpp)
target_link_libraries(bench_check PRIVATE cellmap::check cellmap::collision cellmap::mapping
  cellmap::robot cellmap::test_support nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(bench_check PRIVATE CELLMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CELLMAP_EXE="$<TARGET_FILE:cellmap>")
add_dependencies(bench_check cellmap)
cellmap_target_options(bench_check)
