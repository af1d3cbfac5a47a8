#!/bin/bash
# One cellmap run over the nodes of a Slurm allocation (README "Bigger than one machine"):
# every task is one rank; each reads the dataset from the shared folder, inserts its share of the
# map's tiles, and rank 0 merges them and writes the output folder.
#
#   sbatch tools/slurm/cellmap.sbatch config/default.yaml
#
#SBATCH --job-name=cellmap
#SBATCH --ntasks=4
#SBATCH --cpus-per-task=8
#SBATCH --mem-per-cpu=2G
#SBATCH --time=01:00:00
#SBATCH --output=cellmap-%j.log
set -euo pipefail
config="${1:?usage: sbatch tools/slurm/cellmap.sbatch CONFIG [cellmap run options]}"
shift

# Each rank inserts on the cores Slurm gave its task (map.octomap.threads).
# srun starts the ranks itself where Open MPI was built with Slurm's PMIx (srun --mpi=list shows
# pmix). Without it, use mpirun inside the allocation instead: it reads the allocation's nodes.
if srun --mpi=list 2>&1 | grep -q pmix; then
  srun --mpi=pmix cellmap run "$config" --set "map.octomap.threads=${SLURM_CPUS_PER_TASK:-0}" "$@"
else
  mpirun -np "$SLURM_NTASKS" cellmap run "$config" \
    --set "map.octomap.threads=${SLURM_CPUS_PER_TASK:-0}" "$@"
fi
