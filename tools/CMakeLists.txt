add_subdirectory(simulator)
add_subdirectory(render)
add_subdirectory(bench)
add_subdirectory(cellmap)
