add_executable(cellmap main.cpp)
target_link_libraries(cellmap PRIVATE cellmap::stages cellmap::mapping cellmap::simulator cellmap::render CLI11::CLI11)
cellmap_target_options(cellmap)
