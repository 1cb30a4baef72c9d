#!/usr/bin/env python3
"""The figure of docs/validation.md, "Ground resonance of elastic blades", from the CLI.

    cargo build --release -p blade-cli
    python3 scripts/ground_resonance_figures.py [path/to/blade] [output dir, default docs/img]

Needs matplotlib. The shipped 242-coordinate rotor `representative_rotor_20` (four elastic blades of
the representative blade on a hub moving in the plane of the rotor) with its airframe undamped
(C_x = C_y = 0) and a weak lag damper (c_zeta_1 = 1000 N m s/rad), so that ground resonance appears:
`blade stability --method mbc` over 10 to 40 rad/s with the blades' elastic joints as derived (x1)
and stiffened x10, x100, x10^4 (every joint stiffness `k_j_*`, j >= 2, scaled; the root hinges, the
pitch-link spring and the lag damper unchanged). The rigid-blade rotor it must approach: the same
blade file at 2 segments (the fewest its sweep kink allows) with its one elastic joint stiffened
x10^6, interpreted: two rigid pieces locked together are one rigid blade with the same mass,
centre of mass and inertia. Writes ground_resonance_elastic.png and prints the unstable ranges.
"""
import json
import os
import re
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

BLADE = sys.argv[1] if len(sys.argv) > 1 else "target/release/blade"
OUT = sys.argv[2] if len(sys.argv) > 2 else "docs/img"
WORK = tempfile.mkdtemp(prefix="ground-resonance-")
BLADE_FILE = "blade-models/blades/representative_rotor.toml"
OMEGA = "10:40:0.5"
WEAK = ["--set", "C_x=0", "--set", "C_y=0", "--set", "c_zeta_1=1000"]


def stiffnesses(description):
    """The elastic joints' stiffness parameters (joint 2 on) of a model description, with defaults."""
    text = open(description).read()
    found = re.findall(r'name = "(k_(\d+)_[a-z_]+)"\ndefault = ([-0-9.eE+]+)', text)
    return {name: float(value) for name, joint, value in found if int(joint) >= 2}


def stability(tag, source, scale, defaults):
    out = os.path.join(WORK, tag)
    sets = []
    for name, value in sorted(defaults.items()):
        sets += ["--set", f"{name}={value * scale!r}"]
    subprocess.run([BLADE, "stability", *source, "--omega", OMEGA, "--method", "mbc", *WEAK, *sets, "--out", out], check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "stability.json")) as f:
        d = json.load(f)
    omega = [p["omega"] for p in d["points"]]
    least = [max(m["real_part"] for m in p["modes"]) for p in d["points"]]
    return omega, least, d["unstable_ranges"]


def main():
    os.makedirs(OUT, exist_ok=True)
    rotor = stiffnesses("blade-models/models/representative_rotor_20.toml")
    two = os.path.join(WORK, "rotor_2.toml")
    subprocess.run([BLADE, "chain", "--blade", BLADE_FILE, "--segments", "2", "--name", "rotor_2", "--out", two], check=True, stdout=subprocess.DEVNULL)
    rigid = stiffnesses(two)
    cases = [(f"elastic x{s:g}", ["--model", "representative_rotor_20"], s, rotor) for s in (1.0, 10.0, 100.0, 1e4)]
    cases.append(("rigid blades (2 pieces locked)", ["--blade", BLADE_FILE, "--segments", "2"], 1e6, rigid))
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for k, (label, source, scale, defaults) in enumerate(cases):
        omega, least, ranges = stability(f"case{k}", source, scale, defaults)
        spans = ", ".join(f"{r['from']:.2f} to {r['to']:.2f} rad/s ({r['mode']}, max {r['largest_real_part']:.4f} 1/s at {r['at']:.2f})" if r["to"] is not None else f"from {r['from']:.2f} rad/s ({r['mode']})" for r in ranges)
        print(f"{label}: unstable {spans or 'nowhere'}")
        style = dict(color="black", linestyle="--", linewidth=2.0) if k == len(cases) - 1 else dict(linewidth=1.4)
        ax.plot(omega, least, label=label, **style)
    ax.axhline(0.0, color="grey", linewidth=0.8)
    ax.set_xlabel("rotor speed Omega [rad/s]")
    ax.set_ylabel("largest real part [1/s]")
    ax.set_title("Ground resonance, representative rotor (airframe undamped, lag damper 1000 N m s/rad)")
    ax.title.set_fontsize(9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = os.path.join(OUT, "ground_resonance_elastic.png")
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
