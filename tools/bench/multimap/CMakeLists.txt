# The Multimap benchmark (not a test): build vs one leaf iteration vs the plain reference, memory,
# and build time against source density. Run it from a Release build.
add_executable(bench_multimap bench_multimap.cpp)
target_link_libraries(bench_multimap PRIVATE cellmap::multimap cellmap::mapping)
target_compile_definitions(bench_multimap PRIVATE CELLMAP_SHARED_DATA="${CELLMAP_SHARED_DATA}")
cellmap_target_options(bench_multimap)
