# The localization benchmark (not a test): our point-to-plane ICP and GICP against PCL's ICP and
# GICP on the same scenes, model and start. Run it from a Release build.
add_executable(bench_localize bench_localize.cpp)
target_link_libraries(bench_localize PRIVATE cellmap::localization cellmap::localization_stage pcl_common pcl_kdtree
  pcl_search pcl_registration)
target_include_directories(bench_localize SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(bench_localize PRIVATE CELLMAP_SHARED_DATA="${CELLMAP_SHARED_DATA}")
cellmap_target_options(bench_localize)
