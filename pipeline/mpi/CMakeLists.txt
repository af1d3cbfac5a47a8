# The ranks of an mpirun launch: the only target that links MPI (ranks_none.cpp without it).
if(CELLMAP_MPI)
  cellmap_library(mpi
    SOURCES ranks_common.cpp ranks_mpi.cpp
    PUBLIC_DEPS cellmap::core
    PRIVATE_DEPS MPI::MPI_CXX)
else()
  cellmap_library(mpi
    SOURCES ranks_common.cpp ranks_none.cpp
    PUBLIC_DEPS cellmap::core)
endif()
