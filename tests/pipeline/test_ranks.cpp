// Launch detection (pipeline/mpi/ranks.hpp): MPI is initialised only where a launcher says this
// process is one of several ranks, so a plain `cellmap run` never touches it; outside mpirun
// every process is rank 0 of 1.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "pipeline/mpi/ranks.hpp"

namespace cellmap {
namespace {

/// Sets the variables for its lifetime, having cleared every launcher's.
class LauncherEnv {
 public:
  explicit LauncherEnv(const std::vector<std::pair<std::string, std::string>>& vars) {
    for (const char* name : kNames) unsetenv(name);
    for (const auto& [name, value] : vars) setenv(name.c_str(), value.c_str(), 1);
  }
  ~LauncherEnv() {
    for (const char* name : kNames) unsetenv(name);
  }
  LauncherEnv(const LauncherEnv&) = delete;
  LauncherEnv& operator=(const LauncherEnv&) = delete;

 private:
  static constexpr const char* kNames[] = {
      "OMPI_COMM_WORLD_SIZE", "PMI_SIZE",  "SLURM_PROCID",   "SLURM_STEP_NUM_TASKS",
      "SLURM_NTASKS",         "PMIX_RANK", "PMIX_UNIV_SIZE", "CELLMAP_NO_RANKS"};
};

TEST(Ranks, APlainProcessIsRankZeroOfOne) {
  const LauncherEnv env({});
  EXPECT_FALSE(ranks::launchedAsRanks());
  EXPECT_EQ(ranks::rank(), 0);
  EXPECT_EQ(ranks::size(), 1);
  EXPECT_EQ(ranks::name(0), "rank 0 of 1");
}

/// launchedAsRanks() with just these variables set.
bool launchedWith(const std::vector<std::pair<std::string, std::string>>& vars) {
  const LauncherEnv env(vars);
  return ranks::launchedAsRanks();
}

TEST(Ranks, TheLaunchersOfSeveralRanksAreRecognised) {
  EXPECT_TRUE(launchedWith({{"OMPI_COMM_WORLD_SIZE", "2"}}));
  EXPECT_TRUE(launchedWith({{"PMI_SIZE", "4"}}));
  EXPECT_TRUE(launchedWith({{"SLURM_PROCID", "1"}, {"SLURM_STEP_NUM_TASKS", "3"}}));
  EXPECT_TRUE(launchedWith({{"PMIX_RANK", "0"}, {"PMIX_UNIV_SIZE", "2"}}));
}

TEST(Ranks, OneRankABatchScriptOrARunABatchStartedIsNot) {
  EXPECT_FALSE(launchedWith({{"OMPI_COMM_WORLD_SIZE", "1"}}));
  EXPECT_FALSE(launchedWith({{"PMIX_RANK", "0"}}));
  // An sbatch script's own shell: a task of the allocation, but no step of several.
  EXPECT_FALSE(launchedWith({{"SLURM_PROCID", "0"}, {"SLURM_NTASKS", "4"}}));
  EXPECT_FALSE(launchedWith({{"OMPI_COMM_WORLD_SIZE", "2"}, {"CELLMAP_NO_RANKS", "1"}}));
  EXPECT_FALSE(launchedWith({{"OMPI_COMM_WORLD_SIZE", "two"}}));
}

}  // namespace
}  // namespace cellmap
