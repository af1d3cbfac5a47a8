add_subdirectory(multimap)
add_subdirectory(localize)
