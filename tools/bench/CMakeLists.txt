add_subdirectory(multimap)
add_subdirectory(localize)
add_subdirectory(insert)
