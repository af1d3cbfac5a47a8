#pragma once
/// Ranks: this process as one of several started by `mpirun -np N` (or `srun`), and the few
/// messages the ranks exchange. The only place that knows MPI: a build without it
/// (CELLMAP_MPI=OFF) links ranks_none.cpp instead, where every process is rank 0 of 1 and a launch
/// by mpirun is refused with a message saying so.
///
/// MPI is initialised only when the environment says a launcher started this process as one of
/// several ranks (launchedAsRanks()), so a plain `cellmap run` never touches it.
#include <cstdint>
#include <string>
#include <string_view>

namespace cellmap::ranks {

/// Whether mpirun or srun started this process as one of more than one rank: Open MPI's
/// OMPI_COMM_WORLD_SIZE, PMIx's PMIX_RANK with a size above, MPICH's PMI_SIZE or Slurm's
/// SLURM_NTASKS with SLURM_PROCID; never when CELLMAP_NO_RANKS=1 (what `cellmap batch` sets for
/// the runs it starts). Reads the environment only.
[[nodiscard]] bool launchedAsRanks();

/// Whether this build can run as ranks (built with MPI).
[[nodiscard]] bool available();

/// The ranks of this process's lifetime: initialises MPI if launchedAsRanks() (throws Error if
/// the build has no MPI), and finalizes it when destroyed. One per process, in main().
class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

/// This process's rank, 0 to size() - 1 (0 outside a Session launched as ranks).
[[nodiscard]] int rank();
/// The number of ranks (1 outside a Session launched as ranks).
[[nodiscard]] int size();
/// "rank 2 of 3".
[[nodiscard]] std::string name(int rank);

/// Sends `bytes` to rank `to` (in chunks of at most 64 MiB); the receiver calls receive(from).
/// Throws Error naming both ranks when the message cannot be sent (a rank has died).
void send(int to, std::string_view bytes);
/// The next message send() sent from rank `from`. Throws Error naming the rank when it cannot be
/// received.
[[nodiscard]] std::string receive(int from);
/// Waits until every rank has called it.
void barrier();

/// Says that no other rank waits on this one any more (its share is sent, or received): an error
/// after it ends this rank alone, one before it ends every rank (abortAll).
void release();
[[nodiscard]] bool released();

/// Ends every rank of the run with `exit_code` (MPI_Abort): for an error that leaves other ranks
/// waiting on this one. Returns only outside a Session launched as ranks.
void abortAll(int exit_code);

}  // namespace cellmap::ranks
