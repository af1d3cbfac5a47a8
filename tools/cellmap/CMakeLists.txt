add_executable(cellmap main.cpp cli_units.cpp import_command.cpp import_cloud_command.cpp check_command.cpp
  init_command.cpp batch_command.cpp render_command.cpp render_robot.cpp
  merge_command.cpp)
target_link_libraries(cellmap PRIVATE cellmap::stages cellmap::mapping cellmap::simulator cellmap::render CLI11::CLI11)
target_link_libraries(cellmap PRIVATE cellmap::import)
cellmap_target_options(cellmap)
