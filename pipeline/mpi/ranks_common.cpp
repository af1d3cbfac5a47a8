#include <cstdlib>
#include <string>

#include "pipeline/mpi/ranks.hpp"

namespace cellmap::ranks {

namespace {
bool g_released = false;

/// The variable's value as a number, or 0 where absent or not a number.
long envNumber(const char* name) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return 0;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  return *end == '\0' ? n : 0;
}
bool envSet(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0';
}
}  // namespace

bool launchedAsRanks() {
  if (const char* off = std::getenv("CELLMAP_NO_RANKS"); off != nullptr && std::string(off) == "1")
    return false;
  // Open MPI's mpirun (also under srun with its PMIx support): the world's size.
  if (envSet("OMPI_COMM_WORLD_SIZE")) return envNumber("OMPI_COMM_WORLD_SIZE") > 1;
  // MPICH-style PMI (Hydra's mpiexec, srun --mpi=pmi2).
  if (envSet("PMI_SIZE")) return envNumber("PMI_SIZE") > 1;
  // Slurm's srun, one task of a step of several (a batch script's own shell has no step size).
  if (envSet("SLURM_PROCID")) return envNumber("SLURM_STEP_NUM_TASKS") > 1;
  // A bare PMIx launcher (prterun) names a rank but no size: the universe's.
  if (envSet("PMIX_RANK")) return envNumber("PMIX_UNIV_SIZE") > 1 || envNumber("PMIX_RANK") > 0;
  return false;
}

void release() { g_released = true; }
bool released() { return g_released; }

std::string name(int r) { return "rank " + std::to_string(r) + " of " + std::to_string(size()); }

}  // namespace cellmap::ranks
