add_subdirectory(core)

cellmap_library(pipeline
  SOURCES
    atomic_file.cpp
    yaml_io.cpp
  PUBLIC_DEPS cellmap::core yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog)
