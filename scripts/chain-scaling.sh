#!/usr/bin/env bash
# Scaling of segment chains: derivation and emission time, operation counts,
# generated file size, compile time of the generated file and the cost of one
# right-side evaluation, for flap chains of N segments.
#
#   scripts/chain-scaling.sh [N ...]        (default: 2 4 8 12 16 24 32)
#   FAMILIES=representative scripts/chain-scaling.sh 10 20 30 40
#
# Families (FAMILIES, default `uniform general`): `uniform` (the unit blade of
# `blade chain`, link data as multiples of L, m, EI), `general` (every link with
# its own length, mass, spring and damper parameter: nothing combines) and
# `representative` (the representative hingeless blade file at N lag-flap-pitch
# segments, 3N coordinates, written by the release `blade chain`). For each N the description is
# derived with the codegen example `derive_dir` (debug build, as `cargo xtask
# derive` runs), the generated model crate is compiled alone in a scratch
# workspace (release, `cargo build`, dependencies pre-built), and a probe there
# times `Model::acceleration` (median of 21 batches). Writes
# `target/chain-scaling/results.csv`. Takes a few minutes per large N.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$root/target/chain-scaling"
sizes=("${@:-2 4 8 12 16 24 32}")
read -r -a sizes <<<"${sizes[*]}"
mkdir -p "$work"
cargo build -q --manifest-path "$root/Cargo.toml" -p codegen --example derive_dir
derive="$root/target/debug/examples/derive_dir"

params() { printf '[[parameters]]\nname = "%s"\ndefault = %s\nunit = "%s"\n\n' "$1" "$2" "$3"; }
describe() { # family n -> description on stdout
  local fam=$1 n=$2 i
  if [[ $fam == representative ]]; then
    local tmp="$work/representative_$n.written.toml"
    "$root/target/release/blade" chain --blade "$root/blade-models/blades/representative_hingeless.toml" \
      --name "representative_$n" --segments "$n" --out "$tmp" --force >/dev/null
    cat "$tmp"
    return
  fi
  printf '[model]\nname = "%s_%s"\nsummary = "%s flap chain of %s segments"\n\n' "$fam" "$n" "$fam" "$n"
  params Omega 10.0 rad/s; params g 9.81 m/s^2; params a 0.3 m
  if [[ $fam == uniform ]]; then params L 1.0 m; params m 1.0 kg/m; params EI 1.0 'N m^2'; params c_joint 0.01 'N m s/rad'; fi
  if [[ $fam == general ]]; then
    for ((i = 1; i <= n; i++)); do params "r$i" 0.5 m; params "l$i" 1.0 m; params "m$i" 1.0 kg; params "k$i" 100.0 'N m/rad'; params "c$i" 1.0 'N m s/rad'; done
  fi
  printf '[gravity]\nacceleration = "g"\n\n[chain]\nhub_radius = "a"\nrotor_speed = "Omega"\n\n'
  for ((i = 1; i <= n; i++)); do
    printf '[[chain.links]]\nhinge = "flap"\ncoordinate = "beta_%s"\n' "$i"
    if [[ $fam == uniform ]]; then
      local k=$n; ((i == 1)) && k=$((2 * n))
      printf 'hinge_to_mass = "L/%s"\nhinge_to_next = "L/%s"\nmass = "m*L/%s"\nspring = "%s*EI/L"\ndamper = "c_joint"\n\n' $((2 * n)) "$n" "$n" "$k"
    else
      printf 'hinge_to_mass = "r%s"\nhinge_to_next = "l%s"\nmass = "m%s"\nspring = "k%s"\ndamper = "c%s"\n\n' "$i" "$i" "$i" "$i" "$i"
    fi
  done
}

echo "family,segments,derive_s,emit_s,ops_all_after,mf_ops,mf_calls,bytes,compile_s,rhs_ns" >"$work/results.csv"
read -r -a families <<<"${FAMILIES:-uniform general}"
if [[ " ${families[*]} " == *" representative "* ]]; then
  cargo build -q --manifest-path "$root/Cargo.toml" --release -p blade-cli
fi
export CARGO_TARGET_DIR="$work/target"
for fam in "${families[@]}"; do
  for n in "${sizes[@]}"; do
    name="${fam}_$n"
    dir="$work/$name"
    rm -rf "$dir" && mkdir -p "$dir/models"
    describe "$fam" "$n" >"$dir/models/$name.toml"
    report=$("$derive" "$dir/models" "$dir/out" 2>&1 | grep "^$name ")
    # Scratch workspace: the generated model crate and a probe that times it.
    ws="$dir/out"
    crate_pkg="blade-model-${name//_/-}"
    crate_lib="blade_model_${name}"
    cat >"$ws/Cargo.toml" <<TOML
[workspace]
members = ["generated/$name", "probe"]
resolver = "3"
[workspace.package]
version = "0.1.0"
edition = "2024"
rust-version = "1.95"
license = "MIT OR Apache-2.0"
[workspace.dependencies]
blade-core = { path = "$root/blade-core" }
blade-schema = { path = "$root/blade-schema" }
nalgebra = "0.33"
thiserror = "2"
[workspace.lints.rust]
[profile.release]
debug = false
TOML
    mkdir -p "$ws/probe/src"
    cat >"$ws/probe/Cargo.toml" <<TOML
[package]
name = "probe"
version = "0.0.0"
edition = "2024"
publish = false
[dependencies]
$crate_pkg = { path = "../generated/$name" }
TOML
    cat >"$ws/probe/src/main.rs" <<RS
fn main() {
    let m = ${crate_lib}::boxed();
    let n = m.info().dof();
    let (q, qd, qext): (Vec<f64>, Vec<f64>, Vec<f64>) = ((0..n).map(|i| 0.01 * i as f64).collect(), (0..n).map(|i| 0.1 - 0.01 * i as f64).collect(), vec![0.0; n]);
    let mut qdd = vec![0.0; n];
    let batch = 2_000_000 / (n * n) + 100;
    let mut times = Vec::new();
    for _ in 0..21 {
        let start = std::time::Instant::now();
        for k in 0..batch {
            m.acceleration(k as f64 * 1e-6, &q, &qd, &qext, &mut qdd).unwrap();
            std::hint::black_box(&qdd);
        }
        times.push(start.elapsed().as_secs_f64() / batch as f64 * 1e9);
    }
    times.sort_by(f64::total_cmp);
    println!("{:.1}", times[10]);
}
RS
    (cd "$ws" && cargo build -q --release -p blade-core 2>/dev/null || true)   # warm dependencies
    start=$(date +%s.%N)
    (cd "$ws" && cargo build -q --release -p "$crate_pkg")
    compile=$(echo "$(date +%s.%N) - $start" | bc)
    rhs=$(cd "$ws" && cargo run -q --release -p probe)
    # report: name dof=N ops A -> B calls C -> D M+F ops E calls F derive Xs emit Ys bytes Z
    read -r derive_s emit_s after mf_ops mf_calls bytes < <(echo "$report" | sed -E 's/.*ops [0-9]+ -> ([0-9]+) calls [0-9]+ -> [0-9]+ M\+F ops ([0-9]+) calls ([0-9]+) derive ([0-9.]+)s emit ([0-9.]+)s bytes ([0-9]+).*/\4 \5 \1 \2 \3 \6/')
    echo "$fam,$n,$derive_s,$emit_s,$after,$mf_ops,$mf_calls,$bytes,$compile,$rhs" | tee -a "$work/results.csv"
  done
done
