# The pipeline adapter of the Multimap library (which itself links no pipeline).
cellmap_library(multimap_stage
  SOURCES multimap_stages.cpp tile_multimap.cpp
  PUBLIC_DEPS cellmap::multimap cellmap::pipeline cellmap::mapping cellmap::export)
