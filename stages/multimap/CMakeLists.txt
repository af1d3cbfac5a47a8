# The Multimap (the paper's method): areas, depth plan, builder, statistics, guarantee checks and
# the plain reference used as the test oracle. OctoMap and the core only: no pipeline, no PCL.
cellmap_library(multimap
  SOURCES
    area.cpp
    depth_plan.cpp
    multimap_config.cpp
    multimap.cpp
    multimap_stats.cpp
    guarantees.cpp
    reference.cpp
    path_through_map.cpp
  PUBLIC_DEPS cellmap::core octomap octomath)
