# One library per stage family, each adding its own heavy dependency.
add_subdirectory(profiles)
add_subdirectory(filtering)
add_subdirectory(mapping)
add_subdirectory(export)
add_subdirectory(multimap)
add_subdirectory(multimap/stage)
add_subdirectory(localization)
add_subdirectory(localization/stage)
add_subdirectory(import)
add_subdirectory(registration)
add_subdirectory(collision)
add_subdirectory(planning)
add_subdirectory(robot)
add_subdirectory(check)
add_subdirectory(check/stage)

# The closed table of all stages, for the command line and end-to-end tests.
cellmap_library(stages
  SOURCES all_stages.cpp
  PUBLIC_DEPS cellmap::profiles cellmap::filtering cellmap::mapping cellmap::export
    cellmap::multimap_stage cellmap::localization_stage
    cellmap::registration
    cellmap::check_stage)
