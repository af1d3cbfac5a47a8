add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(mpi)

# The framework: YAML config, stages, registry, runner, report. No PCL, no OctoMap.
cellmap_library(pipeline
  SOURCES
    atomic_file.cpp
    config.cpp
    output_folder.cpp
    process_path_io.cpp
    progress.cpp
    registry.cpp
    runner.cpp
    yaml_io.cpp
  PUBLIC_DEPS cellmap::core cellmap::io cellmap::mpi yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog
  PRIVATE_DEPS OpenSSL::Crypto)
target_compile_definitions(cellmap_pipeline PRIVATE CELLMAP_VERSION="${PROJECT_VERSION}")
