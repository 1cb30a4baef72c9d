#!/usr/bin/env bash
# Lists the dependencies of Symbolica whose features differ between
# `cargo xtask derive` (xtask's own resolution) and `cargo test --workspace`
# (the whole workspace with dev-dependencies). Every line printed makes Cargo
# build Symbolica twice; add the missing features to workspace-hack/Cargo.toml. `cargo tree` merges a
# package's host (proc-macro, build script) and target features, so a difference in the host context
# alone is not listed: CI's count of Symbolica builds catches it (a proc-macro dependency of a new
# workspace crate is unified by making workspace-hack depend on that crate, as it does on faer).
# Prints nothing and exits 0 when the two agree.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cargo tree -q -p xtask -f '{p} {f}' --prefix none -e normal,build | sort -u > "$tmp/xtask"
cargo tree -q --workspace -f '{p} {f}' --prefix none -e normal,build,dev | sort -u > "$tmp/workspace"
cargo tree -q -p symbolica -f '{p}' --prefix none -e normal,build | awk '{print $1 " " $2}' | sort -u > "$tmp/symbolica"
python3 - "$tmp" <<'PY'
import sys
tmp = sys.argv[1]
def load(p):
    d = {}
    for line in open(p):
        parts = line.split()
        if len(parts) < 2:
            continue
        feats = [x for x in parts[2:] if not x.startswith("(")]
        d.setdefault((parts[0], parts[1]), set()).update(f for f in ",".join(feats).split(",") if f)
    return d
xtask, ws = load(f"{tmp}/xtask"), load(f"{tmp}/workspace")
deps = {tuple(l.split()[:2]) for l in open(f"{tmp}/symbolica") if l.strip()}
bad = 0
for key in sorted(deps):
    if key in ws and ws[key] != xtask.get(key, set()):
        bad += 1
        print(f"{key[0]} {key[1]}: the workspace adds {sorted(ws[key] - xtask.get(key, set()))}")
sys.exit(1 if bad else 0)
PY
