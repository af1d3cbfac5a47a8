# The insertion benchmark (not a test): stock per-profile insertPointCloud (eager and lazy) against
# map.octomap's parallel and tiled methods and map.endpoints, on the default pipeline's cloud and a
# ~5 M-point simulated recording; checks the trees are identical. Run it from a Release build;
# results in RESULTS.md.
add_executable(bench_insert bench_insert.cpp)
target_link_libraries(bench_insert PRIVATE cellmap::stages cellmap::mapping cellmap::simulator)
target_compile_definitions(bench_insert PRIVATE CELLMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cellmap_target_options(bench_insert)
