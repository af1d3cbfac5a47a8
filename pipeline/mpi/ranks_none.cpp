// The ranks of a build without MPI (CELLMAP_MPI=OFF): one process, rank 0 of 1.
#include "pipeline/core/error.hpp"
#include "pipeline/mpi/ranks.hpp"

namespace cellmap::ranks {

bool available() { return false; }

Session::Session() {
  if (launchedAsRanks())
    throw Error(
        "mpirun started cellmap as one of several ranks, but this cellmap was built without MPI "
        "(CELLMAP_MPI=OFF): rebuild with libopenmpi-dev installed, or run it without mpirun");
}

Session::~Session() = default;

int rank() { return 0; }
int size() { return 1; }

void send(int to, std::string_view /*bytes*/) {
  throw Error("cannot send to " + name(to) + ": this cellmap was built without MPI");
}

std::string receive(int from) {
  throw Error("cannot receive from " + name(from) + ": this cellmap was built without MPI");
}

void barrier() {}

void abortAll(int /*exit_code*/) {}

}  // namespace cellmap::ranks
