#!/bin/bash
# sweep.sbatch: a fragsed sweep on a Slurm cluster, through MPI (docs/sweep.md).
#   sbatch examples/slurm/sweep.sbatch examples/sweep/lattice3d.sweep runs/lattice3d
# Resubmit the same command after a time limit, a node failure or scancel: the
# sweep resumes (nothing finished is rerun; unfinished jobs continue from their
# checkpoints) -- `--resume` with a SWEEPFILE starts the sweep when DIR holds none yet.
#
# Layout: one MPI rank per job slot, one core per job (--threads-per-job 1).
# For jobs of several threads, set --cpus-per-task=T and --threads-per-job T.
#SBATCH --job-name=fragsed-sweep
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=32
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --output=fragsed-sweep-%j.out
# Slurm sends SIGTERM at the time limit and SIGKILL KillWait seconds later; ask
# for a signal earlier so that every job has time to write its checkpoint.
#SBATCH --signal=B:TERM@300
set -eu
sweepfile=${1:?usage: sbatch sweep.sbatch SWEEPFILE DIR}
dir=${2:?usage: sbatch sweep.sbatch SWEEPFILE DIR}
# The sweep directory must be on a file system that every node sees.
# fragsed-mpi runs each job as `fragsed run`, the binary next to it.
srun --kill-on-bad-exit=0 build/fragsed-mpi sweep "$sweepfile" --out "$dir" --resume \
     --threads-per-job "${SLURM_CPUS_PER_TASK:-1}" &
# Run it in the background so that the batch shell can pass Slurm's SIGTERM on
# (the ranks forward it to the jobs, which write checkpoints and exit 130).
pid=$!
trap 'kill -TERM $pid 2>/dev/null' TERM
code=0
wait $pid || code=$?
# A trapped signal interrupts wait: wait again for the sweep to finish stopping.
if kill -0 $pid 2>/dev/null; then wait $pid || code=$?; fi
exit $code
# An alternative without srun: mpirun -n "$SLURM_NTASKS" build/fragsed-mpi sweep ...
