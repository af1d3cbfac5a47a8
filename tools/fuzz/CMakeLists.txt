# Fuzz targets, one per reader (tools/fuzz/README.md). Each target's source defines
# LLVMFuzzerTestOneInput and nothing else:
#  - in the normal build (gcc), it is linked with replay_main.cpp into a plain executable that
#    feeds it every file of its regression corpus, corpus/<name>/ (the inputs the fuzzer found
#    crashing, and a few seeds), registered with CTest as fuzz.<name>;
#  - with -DCELLMAP_FUZZ=ON (clang, tools/fuzz/run.sh), it is a libFuzzer binary with ASan and
#    UBSan, fuzz_<name>.
set(CELLMAP_FUZZ_TARGETS "" CACHE INTERNAL "")

function(cellmap_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(fuzz_${name} ${ARG_SOURCES})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  cellmap_target_options(fuzz_${name})
  if(CELLMAP_FUZZ)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
    if(CELLMAP_BUILD_TESTS)
      add_test(NAME fuzz.${name} COMMAND fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
      set_tests_properties(fuzz.${name} PROPERTIES TIMEOUT 300)
    endif()
  endif()
  set(CELLMAP_FUZZ_TARGETS ${CELLMAP_FUZZ_TARGETS} fuzz_${name} CACHE INTERNAL "")
endfunction()

# The readers' shared harness: a refusal (cellmap::Error) is a pass, anything else a finding.
add_library(cellmap_fuzz_support INTERFACE)
target_include_directories(cellmap_fuzz_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(cellmap_fuzz_support INTERFACE cellmap::core)

# OctoMap files, through the one reader every command uses.
cellmap_fuzz_target(bt SOURCES octree_fuzz.cpp DEPS cellmap::mapping cellmap::multimap cellmap_fuzz_support)
target_compile_definitions(fuzz_bt PRIVATE CELLMAP_FUZZ_EXTENSION=".bt")
cellmap_fuzz_target(ot SOURCES octree_fuzz.cpp DEPS cellmap::mapping cellmap::multimap cellmap_fuzz_support)
target_compile_definitions(fuzz_ot PRIVATE CELLMAP_FUZZ_EXTENSION=".ot")

# PCD files through readPointFile() (render, localize) and the loader (profiles.load); a dataset's
# dataset.yaml, stamps.csv and poses.tum through the readers profiles.load uses.
cellmap_fuzz_target(pcd SOURCES pcd_fuzz.cpp DEPS cellmap::profiles cellmap::io cellmap_fuzz_support)
cellmap_fuzz_target(dataset SOURCES dataset_fuzz.cpp DEPS cellmap::profiles cellmap_fuzz_support)
cellmap_fuzz_target(stamps SOURCES stamps_fuzz.cpp DEPS cellmap::profiles cellmap_fuzz_support)
cellmap_fuzz_target(tum SOURCES tum_fuzz.cpp DEPS cellmap::profiles cellmap_fuzz_support)

# Meshes and PLY clouds, through cellmap's own readers (pipeline/io).
cellmap_fuzz_target(ply SOURCES ply_fuzz.cpp DEPS cellmap::io cellmap_fuzz_support)
cellmap_fuzz_target(stl SOURCES stl_fuzz.cpp DEPS cellmap::io cellmap_fuzz_support)
cellmap_fuzz_target(obj SOURCES obj_fuzz.cpp DEPS cellmap::io cellmap_fuzz_support)

# `cellmap import`: every vendor format, pose file and calibration file, through its reader.
cellmap_fuzz_target(import_xz_csv SOURCES import_text_fuzz.cpp DEPS cellmap::import cellmap_fuzz_support)
cellmap_fuzz_target(import_gocator_csv SOURCES import_text_fuzz.cpp
  DEPS cellmap::import cellmap_fuzz_support)
target_compile_definitions(fuzz_import_gocator_csv PRIVATE CELLMAP_FUZZ_GOCATOR=1)
cellmap_fuzz_target(import_sick_json SOURCES import_sick_json_fuzz.cpp
  DEPS cellmap::import cellmap_fuzz_support)
cellmap_fuzz_target(import_images SOURCES import_image_fuzz.cpp
  DEPS cellmap::import cellmap_fuzz_support)
cellmap_fuzz_target(import_robot_profiles SOURCES import_robot_profiles_fuzz.cpp
  DEPS cellmap::import cellmap_fuzz_support)
cellmap_fuzz_target(import_poses SOURCES import_poses_fuzz.cpp
  DEPS cellmap::import cellmap_fuzz_support)
cellmap_fuzz_target(import_calibration SOURCES import_calibration_fuzz.cpp
  DEPS cellmap::import cellmap_fuzz_support)

# Configs, paths, poses, robots, states and scenes (issue 13, brief D): the YAML and URDF
# readers every command uses, checked before yaml-cpp and liburdfdom see the bytes.
cellmap_fuzz_target(config SOURCES config_fuzz.cpp DEPS cellmap::stages cellmap_fuzz_support)
cellmap_fuzz_target(path SOURCES path_fuzz.cpp DEPS cellmap::pipeline cellmap::check
  cellmap_fuzz_support)
cellmap_fuzz_target(pose SOURCES pose_fuzz.cpp DEPS cellmap::pipeline cellmap_fuzz_support)
cellmap_fuzz_target(urdf SOURCES urdf_fuzz.cpp DEPS cellmap::robot cellmap_fuzz_support)
cellmap_fuzz_target(robot SOURCES robot_fuzz.cpp DEPS cellmap::robot cellmap_fuzz_support)
target_compile_definitions(fuzz_robot PRIVATE CELLMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cellmap_fuzz_target(states SOURCES states_fuzz.cpp DEPS cellmap::check cellmap_fuzz_support)
cellmap_fuzz_target(scene SOURCES scene_fuzz.cpp DEPS cellmap::simulator cellmap_fuzz_support)

# Every target at once: cmake --build build-fuzz --target fuzz_all
add_custom_target(fuzz_all DEPENDS ${CELLMAP_FUZZ_TARGETS})
