#!/usr/bin/env bash
# A real Slurm run of sharded commands: a sweep and a stability analysis.
#
# Starts a single-node cluster on this machine (scripts/slurm-local.sh: installs Debian's slurm-wlm
# and munge where they are missing; controller and one node daemon on localhost), submits each job
# array and its dependent merge job with the shipped examples/slurm/submit.sh, waits for them,
# compares each merged directory with an unsharded run byte for byte, and stops the cluster. `.ci/run` runs it; developers skip it with BLADE_SKIP_SLURM=1 (it needs root).
#
#   tests/slurm/run.sh [BLADE_BINARY]
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
if [ "${BLADE_SKIP_SLURM:-0}" = 1 ]; then
    echo "slurm test: skipped (BLADE_SKIP_SLURM=1)"
    exit 0
fi
blade=${1:-$root/target/debug/blade}
[ -x "$blade" ] || { echo "slurm test: no blade binary at $blade (cargo build -p blade-cli)" >&2; exit 1; }
blade=$(cd "$(dirname "$blade")" && pwd)/$(basename "$blade")

work=$(mktemp -d "${TMPDIR:-/tmp}/blade-slurm.XXXXXX")
cluster=$work/cluster
cleanup() { "$root/scripts/slurm-local.sh" stop "$cluster" || true; }
trap cleanup EXIT
"$root/scripts/slurm-local.sh" start "$cluster"
export SLURM_CONF=$cluster/slurm.conf
export BLADE=$blade

# Runs COMMAND ARGUMENTS... as SHARDS shards through examples/slurm/submit.sh, waits for the merge job,
# and compares the merged directory with an unsharded run, byte for byte.
check() {
    local name=$1 shards=$2
    shift 2
    local ids array merge state=
    ids=$("$root/examples/slurm/submit.sh" "$shards" "$work/$name-merged" "$work/$name-shards" "$@")
    read -r array merge <<< "$ids"
    echo "slurm test: $name: array job $array ($shards shards), merge job $merge"
    for _ in $(seq 1 600); do
        state=$(scontrol show job "$merge" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1)
        case "$state" in
            COMPLETED) break ;;
            FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE | PREEMPTED)
                echo "slurm test: $name: merge job $merge ended $state" >&2
                tail -n 20 "$work"/blade-*.out >&2 || true
                exit 1 ;;
        esac
        # A merge job whose dependency can never be met stays pending: a shard failed.
        if scontrol show job "$merge" 2>/dev/null | grep -q 'Reason=DependencyNeverSatisfied'; then
            echo "slurm test: $name: a shard failed (the merge's dependency cannot be met)" >&2
            tail -n 20 "$work"/blade-*.out >&2 || true
            exit 1
        fi
        sleep 1
    done
    [ "$state" = COMPLETED ] || { echo "slurm test: $name: merge job $merge did not finish (state ${state:-unknown})" >&2; exit 1; }
    for k in $(seq 0 $((shards - 1))); do
        [ -s "$work/$name-shards/shard-$k/shard.json" ] || { echo "slurm test: $name: shard $k wrote no shard.json" >&2; exit 1; }
    done
    # The same command unsharded, on this machine, outside Slurm.
    "$blade" "$@" --out "$work/$name-whole" > /dev/null 2>&1
    if ! diff -r --exclude=.blade-lock "$work/$name-whole" "$work/$name-merged"; then
        echo "slurm test: $name: the merged output differs from the unsharded run" >&2
        exit 1
    fi
    local files
    files=$(find "$work/$name-merged" -type f ! -name .blade-lock | wc -l)
    echo "slurm test: $name: $shards shards on Slurm merged into $files files, identical to the unsharded run"
    rm -rf "$work/$name-shards" "$work/$name-merged" "$work/$name-whole"
}

cd "$work"
check sweep 3 sweep --param gamma --values=-45,-30,-15,0,15,30,45 --unit deg --t-end 2 --samples=1000 --plots=svg
check stability 2 stability --model ground_resonance_hammond --omega 16:34:1 --set c_zeta_factor_1=0
echo "slurm test: passed"
