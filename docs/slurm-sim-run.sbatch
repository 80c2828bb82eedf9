#!/bin/bash
# One `sim run` decomposed over the ranks of a Slurm job (docs/parallel.md). Submit with
#   sbatch docs/slurm-sim-run.sbatch sim/scene/presets/fig1.toml fig1.h5
# and, if the job hits its time limit or the node fails, resubmit the same line with --resume:
#   sbatch docs/slurm-sim-run.sbatch --resume fig1.h5
# (the checkpoints under fig1.h5.parts/ resume on any number of ranks).
#SBATCH --job-name=granudrop-sim
#SBATCH --nodes=1
#SBATCH --ntasks=16            # MPI ranks: blocks of the bed (4 x 4 for 16)
#SBATCH --cpus-per-task=1      # OpenMP threads per rank
#SBATCH --time=08:00:00
#SBATCH --signal=B:USR1@300    # SIGUSR1 5 minutes before the limit: sim checkpoints and exits
#SBATCH --output=%x-%j.log
set -euo pipefail

SIM=${SIM:-build/bin/sim}
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
export OMP_PROC_BIND=close OMP_PLACES=cores

if [ "${1:-}" = "--resume" ]; then
  args=(run --resume "$2")
else
  args=(run "$1" -o "$2")
fi
# mpirun (Open MPI) takes the task count and placement from Slurm; `srun --mpi=pmix "$SIM" ...`
# works too where Slurm was built with PMIx. `exec` and the B: in --signal let mpirun receive the
# SIGUSR1, which it forwards to every rank (a SIGTERM it would follow with SIGKILL within
# seconds); sim then writes its checkpoint and exits with 128 + 10.
exec mpirun --bind-to core --map-by slot:PE="$OMP_NUM_THREADS" "$SIM" "${args[@]}"
