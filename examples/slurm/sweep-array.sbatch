#!/usr/bin/env bash
# One shard of a `blade sweep` per task of a Slurm job array.
#
#   sbatch --array=0-$((N-1)) examples/slurm/sweep-array.sbatch SHARD_ROOT SWEEP_ARGUMENTS...
#
# Task K writes shard K of N (N = SLURM_ARRAY_TASK_COUNT) into SHARD_ROOT/shard-K; `merge.sbatch`
# (submitted with --dependency=afterok on this array, see submit.sh) joins them. SWEEP_ARGUMENTS are
# those of `blade sweep` without --out: e.g. `--param gamma --values=-45,0,45 --unit deg`.
# The binary is $BLADE (default: `blade` on PATH); the runs use the task's CPUs.
#SBATCH --job-name=blade-sweep
#SBATCH --output=blade-sweep-%A_%a.out
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit as an array job: sbatch --array=0-N sweep-array.sbatch ...}"
: "${SLURM_ARRAY_TASK_COUNT:?submit as an array job: sbatch --array=0-N sweep-array.sbatch ...}"
root=${1:?usage: sweep-array.sbatch SHARD_ROOT SWEEP_ARGUMENTS...}
shift
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "${BLADE:-blade}" sweep "$@" --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --out "$root/shard-$SLURM_ARRAY_TASK_ID"
