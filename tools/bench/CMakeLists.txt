add_subdirectory(multimap)
