#!/usr/bin/env bash
# Joins the N shards of a sharded blade command into OUT: exactly the files one unsharded run writes.
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID examples/slurm/merge.sbatch OUT SHARD_ROOT N
#SBATCH --job-name=blade-merge
#SBATCH --output=blade-merge-%j.out
#SBATCH --cpus-per-task=1
set -euo pipefail
out=${1:?usage: merge.sbatch OUT SHARD_ROOT N}
root=${2:?usage: merge.sbatch OUT SHARD_ROOT N}
n=${3:?usage: merge.sbatch OUT SHARD_ROOT N}
shards=()
for ((k = 0; k < n; k++)); do
    shards+=("$root/shard-$k")
done
exec "${BLADE:-blade}" merge "$out" "${shards[@]}"
