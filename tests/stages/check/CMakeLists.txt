# Robot states and process paths checked against tiny synthetic maps (a known obstacle) with the
# shipped cellmap_arm: OctoMap, FCL, the robot model; no PCL, no pipeline.
cellmap_test(test_check
  SOURCES test_state_check.cpp test_path_check.cpp test_prepared_robot.cpp
    ../robot/robot_fixtures.cpp
  DEPS cellmap::check yaml-cpp)

# plan.check_path in a pipeline (the box_on_pallet map) and the `cellmap check` command line.
cellmap_test(test_check_stage
  SOURCES test_check_stage.cpp ../collision/collision_test_maps.cpp
  DEPS cellmap::stages cellmap::check_stage cellmap::mapping cellmap::profiles cellmap::filtering)

# `cellmap check` run as a user runs it (exit codes 0 / 1 / 2 and what it prints).
cellmap_test(test_check_cli
  SOURCES test_check_cli.cpp
  DEPS cellmap::robot octomap)
target_compile_definitions(test_check_cli PRIVATE CELLMAP_EXE="$<TARGET_FILE:cellmap>")
add_dependencies(test_check_cli cellmap)
set(cellmap_exe $<TARGET_FILE:cellmap>)
add_test(NAME cli.check_help COMMAND ${cellmap_exe} check --help)
set_tests_properties(cli.check_help PROPERTIES PASS_REGULAR_EXPRESSION "DEGREES.*--states.*--path")
add_test(NAME cli.check_missing_map COMMAND ${cellmap_exe} check ${PROJECT_BINARY_DIR}/no_such_map.bt
  --robot ${PROJECT_SOURCE_DIR}/datasets/robots/cellmap_arm/robot.yaml --joints 0,0,0,0,0,0)
set_tests_properties(cli.check_missing_map PROPERTIES WILL_FAIL TRUE)
