cmake_minimum_required(VERSION 3.22)
# C is enabled because Debian's PCL config pulls in VTK, which looks for MPI::MPI_C.
project(cellmap VERSION 0.1.0 LANGUAGES C CXX)

option(CELLMAP_WERROR "Treat warnings as errors (on in CI)" OFF)
option(CELLMAP_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(CELLMAP_BUILD_TESTS "Build the GoogleTest suites" ON)
# The readers' fuzz targets as libFuzzer binaries (clang; tools/fuzz/run.sh sets it up). Off: they
# are plain executables that replay their regression corpus under CTest.
option(CELLMAP_FUZZ "Build tools/fuzz as libFuzzer targets (clang, ASan + UBSan)" OFF)
if(CELLMAP_FUZZ)
  # Nothing may hide a sanitizer's report: SilenceStderr (pipeline/progress.hpp) stays quiet.
  add_compile_definitions(CELLMAP_FUZZING)
endif()

include(tools/cmake/cellmap_target.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(liblzf REQUIRED)
find_package(CLI11 REQUIRED)
find_package(octomap REQUIRED)
find_package(PCL 1.12 REQUIRED COMPONENTS common io filters kdtree search features registration
  segmentation sample_consensus)
find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(fcl 0.7 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_package(ompl REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
# Insertion spread over the ranks of `mpirun -np N cellmap run` (pipeline/mpi): on where MPI is
# found. Off, cellmap builds and runs threaded, and refuses a launch by mpirun.
find_package(MPI COMPONENTS CXX)
option(CELLMAP_MPI "Spread map.octomap and cellmap batch over MPI ranks (Open MPI)" ${MPI_CXX_FOUND})
if(CELLMAP_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "CELLMAP_MPI is on but no MPI was found: install libopenmpi-dev "
    "(tools/setup.sh does) or configure with -DCELLMAP_MPI=OFF")
endif()

# The data beside the checkout (../shared/data): tests that need it skip where it is absent.
get_filename_component(CELLMAP_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)

# Before the subdirectories: tools/fuzz registers its corpus replays (fuzz.<target>) with CTest.
if(CELLMAP_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(pipeline)
add_subdirectory(stages)
add_subdirectory(tools)

if(CELLMAP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
