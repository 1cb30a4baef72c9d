#!/usr/bin/env bash
# Submits a sharded blade command to Slurm: a job array of N shards, then a merge job that runs when
# every shard succeeded (afterok).
#
#   examples/slurm/submit.sh N OUT SHARD_ROOT COMMAND ARGUMENTS...
#   examples/slurm/submit.sh 8 out/gamma out/gamma-shards sweep --model lag_flap --param gamma --values=-45,-30,-15,0,15,30,45 --unit deg
#   examples/slurm/submit.sh 4 out/gr out/gr-shards stability --model ground_resonance_hammond --omega 1:40:0.1
#
# COMMAND is `sweep`, `stability`, `campbell` or `modes` (with --param); ARGUMENTS are its own, without
# --out and --shard.
# Prints the two job ids (array, merge). Extra sbatch options (partition, account, time) go in
# SBATCH_OPTIONS, e.g. SBATCH_OPTIONS="--partition=short --time=01:00:00"; the binary is $BLADE
# (default `blade` on PATH), passed to the jobs with the rest of the environment.
set -euo pipefail
usage="usage: submit.sh N OUT SHARD_ROOT COMMAND ARGUMENTS..."
n=${1:?$usage}
out=${2:?$usage}
root=${3:?$usage}
shift 3
[ $# -ge 1 ] || { echo "$usage" >&2; exit 2; }
case $n in
    '' | *[!0-9]* | 0) echo "submit.sh: N must be a whole number of shards, at least 1 (got \`$n\`)" >&2; exit 2 ;;
esac
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$root"
# shellcheck disable=SC2086
array=$(sbatch --parsable ${SBATCH_OPTIONS:-} --array=0-$((n - 1)) "$here/shard-array.sbatch" "$root" "$@")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_OPTIONS:-} --dependency=afterok:"$array" "$here/merge.sbatch" "$out" "$root" "$n")
merge=${merge%%;*}
echo "$array $merge"
