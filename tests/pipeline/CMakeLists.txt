cellmap_test(test_pipeline
  SOURCES test_config.cpp test_runner.cpp test_geometry.cpp test_atomic_file.cpp test_process_path.cpp
    test_output_folder.cpp
    test_yaml_io.cpp
    test_user_messages.cpp
    test_progress.cpp
    test_ranks.cpp
  DEPS cellmap::pipeline GTest::gmock)

# Whole `cellmap run`s killed, run concurrently and run on a full disk (the commit's promises).
# 200 kills of whole runs take ~330 process starts: minutes on a loaded machine.
cellmap_test(test_commit_cli TIMEOUT 1500
  SOURCES test_commit_cli.cpp
  DEPS cellmap::pipeline GTest::gmock)
target_compile_definitions(test_commit_cli PRIVATE CELLMAP_EXE="$<TARGET_FILE:cellmap>")
add_dependencies(test_commit_cli cellmap)

# `cellmap run` with stderr in a file: one line per stage, no carriage return, nothing on stdout.
cellmap_test(test_progress_cli SOURCES test_progress_cli.cpp DEPS GTest::gmock nlohmann_json::nlohmann_json)
target_compile_definitions(test_progress_cli PRIVATE CELLMAP_EXE="$<TARGET_FILE:cellmap>")
add_dependencies(test_progress_cli cellmap)
