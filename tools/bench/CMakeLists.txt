add_subdirectory(multimap)
add_subdirectory(localize)
add_subdirectory(registration)
add_subdirectory(insert)
