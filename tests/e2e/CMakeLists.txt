cellmap_test(test_e2e
  SOURCES test_pipeline_e2e.cpp test_localization_e2e.cpp test_localize_sick.cpp
    test_localize_bunny.cpp test_tiled_e2e.cpp
  DEPS cellmap::stages cellmap::multimap cellmap::simulator cellmap::import GTest::gmock)

# The command line itself: exit codes and messages a user sees.
set(cellmap_exe $<TARGET_FILE:cellmap>)
add_test(NAME cli.version COMMAND ${cellmap_exe} --version)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "cellmap ${PROJECT_VERSION}")
add_test(NAME cli.stages COMMAND ${cellmap_exe} stages)
set_tests_properties(cli.stages PROPERTIES PASS_REGULAR_EXPRESSION
  "export.octree.*filter.crop_box.*filter.voxel_grid.*leaf_size +length +default 1 mm.*map.octomap.*profiles.load")
add_test(NAME cli.stats_missing_file COMMAND ${cellmap_exe} stats ${PROJECT_BINARY_DIR}/no_such_map.bt)
set_tests_properties(cli.stats_missing_file PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.run_missing_config COMMAND ${cellmap_exe} run ${PROJECT_BINARY_DIR}/no_such_config.yaml)
set_tests_properties(cli.run_missing_config PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.usage_error COMMAND ${cellmap_exe} frobnicate)
set_tests_properties(cli.usage_error PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.multimap_missing_map COMMAND ${cellmap_exe} multimap ${PROJECT_BINARY_DIR}/no_such_map.bt
  --path ${PROJECT_SOURCE_DIR}/datasets/box_on_pallet/paths/case1_edge_world.yaml -o ${PROJECT_BINARY_DIR}/mm.bt)
set_tests_properties(cli.multimap_missing_map PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.render_help COMMAND ${cellmap_exe} render --help)
set_tests_properties(cli.render_help PROPERTIES PASS_REGULAR_EXPRESSION "--azimuth")
add_test(NAME cli.localize_global_missing_scene COMMAND ${cellmap_exe} localize
  ${PROJECT_BINARY_DIR}/no_such_scene.pcd ${PROJECT_SOURCE_DIR}/datasets/box_on_pallet/part/part.stl
  --initial global -o ${PROJECT_BINARY_DIR}/pose.yaml)
set_tests_properties(cli.localize_global_missing_scene PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.render_model_needs_pose COMMAND ${cellmap_exe} render
  ${PROJECT_BINARY_DIR}/no_such_map.bt --model ${PROJECT_SOURCE_DIR}/datasets/box_on_pallet/part/part.stl
  -o ${PROJECT_BINARY_DIR}/picture.png)
set_tests_properties(cli.render_model_needs_pose PROPERTIES PASS_REGULAR_EXPRESSION
  "--model and --pose go together")

# `cellmap localize` as a user runs it (the viewpoint and the model faces sampled).
cellmap_test(test_localize_cli SOURCES test_localize_cli.cpp)
target_compile_definitions(test_localize_cli PRIVATE CELLMAP_EXE="$<TARGET_FILE:cellmap>")
add_dependencies(test_localize_cli cellmap)

# `cellmap run` of the shipped configs: the verdict, its last line and its exit code.
cellmap_test(test_run_cli SOURCES test_run_cli.cpp DEPS GTest::gmock nlohmann_json::nlohmann_json)
target_compile_definitions(test_run_cli PRIVATE CELLMAP_EXE="$<TARGET_FILE:cellmap>")
add_dependencies(test_run_cli cellmap)

# Preflight, `import`'s next command, `cellmap init` and `cellmap batch` as a user runs them.
cellmap_test(test_init_batch_cli SOURCES test_init_batch_cli.cpp DEPS GTest::gmock nlohmann_json::nlohmann_json)
target_compile_definitions(test_init_batch_cli PRIVATE CELLMAP_EXE="$<TARGET_FILE:cellmap>")
add_dependencies(test_init_batch_cli cellmap)

# README "Your own data in five commands": its commands run, and print what it shows.
cellmap_test(test_five_commands SOURCES test_five_commands.cpp)
target_compile_definitions(test_five_commands PRIVATE CELLMAP_EXE="$<TARGET_FILE:cellmap>")
add_dependencies(test_five_commands cellmap)

# Benchmark results the README quotes, against their RESULTS.md; the reader of documents' numbers.
cellmap_test(test_doc_numbers SOURCES test_doc_numbers.cpp)

# config/paper_experiment.md: Table 1, Table 2's maps and the sentences on them are what
# multimap_case1/2.yaml make (with and without bench_planning's radius outlier filter).
cellmap_test(test_paper_experiment SOURCES test_paper_experiment.cpp
  DEPS cellmap::stages nlohmann_json::nlohmann_json)

# `mpirun -np N cellmap run` and `cellmap batch` (pipeline/mpi): skipped without MPI or mpirun.
cellmap_test(test_mpi_cli SOURCES test_mpi_cli.cpp DEPS GTest::gmock nlohmann_json::nlohmann_json)
if(CELLMAP_MPI)
  set(cellmap_mpirun "${MPIEXEC_EXECUTABLE}")
  set(cellmap_with_mpi 1)
else()
  set(cellmap_mpirun "")
  set(cellmap_with_mpi 0)
endif()
target_compile_definitions(test_mpi_cli PRIVATE CELLMAP_EXE="$<TARGET_FILE:cellmap>"
  CELLMAP_MPIRUN="${cellmap_mpirun}" CELLMAP_BUILT_WITH_MPI=${cellmap_with_mpi})
add_dependencies(test_mpi_cli cellmap)
