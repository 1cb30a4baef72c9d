#!/usr/bin/env bash
# A real Slurm run of a sharded sweep (issue: sweeps sharded on a Slurm cluster).
#
# Starts a single-node cluster on this machine (scripts/slurm-local.sh: installs Debian's slurm-wlm
# and munge where they are missing; controller and one node daemon on localhost), submits the job
# array and the dependent merge job with the shipped examples/slurm/submit.sh, waits for them,
# compares the merged directory with an unsharded run of the same sweep byte for byte, and stops the
# cluster. `.ci/run` runs it; developers skip it with BLADE_SKIP_SLURM=1 (it needs root).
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

sweep=(--param gamma --values=-45,-30,-15,0,15,30,45 --unit deg --t-end 2 --samples=1000 --plots=svg)
shards=3
cd "$work"
read -r array merge < <("$root/examples/slurm/submit.sh" "$shards" "$work/merged" "$work/shards" "${sweep[@]}")
echo "slurm test: array job $array ($shards shards), merge job $merge"

# Wait for the merge job (it runs after every array task succeeded).
state=
for _ in $(seq 1 600); do
    state=$(scontrol show job "$merge" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1)
    case "$state" in
        COMPLETED) break ;;
        FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE | PREEMPTED)
            echo "slurm test: merge job $merge ended $state" >&2
            tail -n 20 "$work"/blade-*.out >&2 || true
            exit 1 ;;
    esac
    # A merge job whose dependency can never be met stays pending: report the array's failure.
    if scontrol show job "$merge" 2>/dev/null | grep -q 'Reason=DependencyNeverSatisfied'; then
        echo "slurm test: a shard failed (the merge's dependency cannot be met)" >&2
        tail -n 20 "$work"/blade-*.out >&2 || true
        exit 1
    fi
    sleep 1
done
[ "$state" = COMPLETED ] || { echo "slurm test: merge job $merge did not finish (state ${state:-unknown})" >&2; exit 1; }
for k in $(seq 0 $((shards - 1))); do
    [ -s "$work/shards/shard-$k/shard.json" ] || { echo "slurm test: shard $k wrote no shard.json" >&2; exit 1; }
done

# The same sweep unsharded, on this machine, outside Slurm.
"$blade" sweep "${sweep[@]}" --out "$work/whole" > /dev/null
if ! diff -r --exclude=.blade-lock "$work/whole" "$work/merged"; then
    echo "slurm test: the merged output differs from the unsharded run" >&2
    exit 1
fi
files=$(find "$work/merged" -type f ! -name .blade-lock | wc -l)
echo "slurm test: passed: $shards shards on Slurm merged into $files files, identical to the unsharded run"
rm -rf "$work/shards" "$work/merged" "$work/whole"
