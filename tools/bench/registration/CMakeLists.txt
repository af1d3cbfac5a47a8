# The registration benchmark (not a test): our ICP and GICP and PCL's NDT through registerPasses,
# PCL's ICP and GICP on the same inputs, on the shipped scan with a known error per pass. Release.
add_executable(bench_registration bench_registration.cpp)
target_link_libraries(bench_registration PRIVATE cellmap::registration cellmap::profiles
  cellmap::localization pcl_common pcl_kdtree pcl_search pcl_registration)
target_include_directories(bench_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(bench_registration PRIVATE CELLMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cellmap_target_options(bench_registration)
