#!/usr/bin/env bash
# One shard of a sharded blade command per task of a Slurm job array.
#
#   sbatch --array=0-$((N-1)) examples/slurm/shard-array.sbatch SHARD_ROOT COMMAND ARGUMENTS...
#
# COMMAND is `sweep`, `stability`, `campbell` or `modes`; ARGUMENTS are its arguments without --out
# and --shard (e.g. `sweep --param gamma --values=-45,0,45 --unit deg`). Task K writes shard K of N
# (N = SLURM_ARRAY_TASK_COUNT) into SHARD_ROOT/shard-K; `merge.sbatch` (submitted with
# --dependency=afterok on this array, see submit.sh) joins them. The binary is $BLADE (default:
# `blade` on PATH); the runs use the task's CPUs.
#SBATCH --job-name=blade-shard
#SBATCH --output=blade-shard-%A_%a.out
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit as an array job: sbatch --array=0-N shard-array.sbatch ...}"
: "${SLURM_ARRAY_TASK_COUNT:?submit as an array job: sbatch --array=0-N shard-array.sbatch ...}"
usage="usage: shard-array.sbatch SHARD_ROOT COMMAND ARGUMENTS..."
root=${1:?$usage}
command=${2:?$usage}
shift 2
case $command in
    sweep | stability | campbell | modes) ;;
    *) echo "shard-array.sbatch: \`$command\` is not a command that shards; use sweep, stability, campbell or modes" >&2; exit 2 ;;
esac
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "${BLADE:-blade}" "$command" "$@" --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --out "$root/shard-$SLURM_ARRAY_TASK_ID"
