# The bad-input catalogue: hostile inputs through the real command line (catalogue.hpp).
cellmap_test(test_bad_input
  SOURCES catalogue.cpp cases_usage.cpp cases_octree.cpp cases_output.cpp
    cases_pcd.cpp cases_dataset.cpp cases_mesh.cpp cases_ply_cloud.cpp
    cases_import.cpp
    cases_robot.cpp
    cases_check.cpp
    cases_path.cpp
    cases_config.cpp
    cases_render.cpp
    cases_scene.cpp
    cases_import_cloud.cpp
    cases_preflight.cpp
    cases_init_batch.cpp
    cases_render_units.cpp
    cases_check_query.cpp
    cases_tiled.cpp
    cases_tile_folder.cpp)
target_compile_definitions(test_bad_input PRIVATE CELLMAP_EXE="$<TARGET_FILE:cellmap>")
add_dependencies(test_bad_input cellmap)
