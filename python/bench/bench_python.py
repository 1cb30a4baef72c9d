"""Python overheads of the `blade` package (docs/performance.md, "Python"):

1. `m.acceleration(q, qd)` per call from Python, lag_flap and flap_flap (timeit, median of 7 repeats of 1e5 calls);
2. the paper's 55 s Lag-Flap run (chirp Q1 = 60 sin(2 t^2) on zeta, RK45 at rtol 1e-3, atol 1e-6, 2000 output
   samples) by `scipy.integrate.solve_ivp` with `m.rhs` against the same with a SymPy-lambdified right side
   (Lagrange's equations of `blade-models/models/lag_flap.toml`'s points derived by SymPy: what a SymPy user writes);
   median of 5 runs each, and the two solutions compared;
3. `blade.simulate("lag_flap")` (the paper's run, in process) against `blade simulate` (the CLI, same run, plus
   writing its files), median of 5 each.

    python python/bench/bench_python.py [--blade-bin target/release/blade]

Needs numpy, scipy and sympy.
"""

import argparse
import pathlib
import statistics
import subprocess
import tempfile
import time
import timeit
import tomllib

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

import blade

ROOT = pathlib.Path(__file__).resolve().parents[2]


def per_call(model):
    m = blade.Model(model)
    q, qd = np.array([0.1, -0.1]), np.array([1.0, -1.0])
    runs = timeit.repeat(lambda: m.acceleration(q, qd), number=100_000, repeat=7)
    return statistics.median(runs) / 100_000 * 1e6


def sympy_lag_flap():
    """M(q), F(t, q, qd) of lag_flap by SymPy from the description's points, lambdified."""
    desc = tomllib.loads((ROOT / "blade-models/models/lag_flap.toml").read_text())
    t = sp.Symbol("t")
    params = {p["name"]: p["default"] for p in desc["parameters"]}
    syms = {n: sp.Symbol(n) for n in params}
    qs = [sp.Function(c["name"])(t) for c in desc["coordinates"]]
    names = {c["name"]: f for c, f in zip(desc["coordinates"], qs)}
    local = {**syms, **names, "t": t, "sin": sp.sin, "cos": sp.cos}
    points = {}
    for p in desc["points"]:
        if "sum" in p:
            points[p["name"]] = sum((points[s] for s in p["sum"]), sp.zeros(3, 1))
        else:
            points[p["name"]] = sp.Matrix([sp.sympify(p[k], locals=local) for k in ("x", "y", "z")])
    T = sum(sp.Rational(1, 2) * syms[m["mass"]] * points[m["point"]].diff(t).dot(points[m["point"]].diff(t)) for m in desc["masses"])
    V = sum(syms[m["mass"]] * syms["g"] * points[m["point"]][2] for m in desc["masses"])
    V += sum(sp.Rational(1, 2) * syms[s["stiffness"]] * names[s["coordinate"]] ** 2 for s in desc["springs"])
    D = sum(sp.Rational(1, 2) * syms[d["coefficient"]] * names[d["coordinate"]].diff(t) ** 2 for d in desc["dampers"])
    L = T - V
    qd = [q.diff(t) for q in qs]
    qdd = [q.diff(t, 2) for q in qs]
    eqs = [sp.diff(L.diff(v), t) - L.diff(q) + D.diff(v) for q, v in zip(qs, qd)]
    M = sp.Matrix([[sp.expand(e).coeff(a) for a in qdd] for e in eqs])
    F = -sp.Matrix([e.subs({a: 0 for a in qdd}) for e in eqs])
    Q, Qd = sp.symbols("q0:2"), sp.symbols("qd0:2")
    sub = {**{v: b for v, b in zip(qd, Qd)}, **{q: a for q, a in zip(qs, Q)}}
    M = M.subs(sub).subs(params)
    F = F.subs(sub).subs(params)
    fM = sp.lambdify([t, Q], M, "numpy")
    fF = sp.lambdify([t, Q, Qd], F, "numpy")

    def rhs(tt, y):
        a = np.linalg.solve(np.asarray(fM(tt, y[:2]), dtype=float), np.asarray(fF(tt, y[:2], y[2:]), dtype=float).ravel() + np.array([60.0 * np.sin(2.0 * tt * tt), 0.0]))
        return np.concatenate([y[2:], a])

    return rhs


def paper_run(rhs):
    y0 = [np.pi / 20, -np.pi / 20, 1.0, -1.0]
    return solve_ivp(rhs, (0.0, 55.0), y0, method="RK45", rtol=1e-3, atol=1e-6, t_eval=np.linspace(0.0, 55.0, 2000))


def median_time(f, n):
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--blade-bin", default=str(ROOT / "target/release/blade"))
    args = ap.parse_args()
    for model in ("lag_flap", "flap_flap"):
        print(f"{model}: m.acceleration {per_call(model):.3f} us per call (median of 7 x 1e5)")

    m = blade.Model("lag_flap")

    def ours(tt, y):
        a = m.acceleration(y[:2], y[2:], tt, np.array([60.0 * np.sin(2.0 * tt * tt), 0.0]))
        return np.concatenate([y[2:], a])

    t0 = time.perf_counter()
    theirs = sympy_lag_flap()
    print(f"SymPy derivation and lambdify: {time.perf_counter() - t0:.2f} s (once)")
    a, b = paper_run(ours), paper_run(theirs)
    print(f"solutions: {a.nfev} and {b.nfev} evaluations, largest difference {np.abs(a.y - b.y).max():.2e} (max |y| {np.abs(a.y).max():.2f})")
    ta, tb = median_time(lambda: paper_run(ours), 5), median_time(lambda: paper_run(theirs), 5)
    print(f"55 s LF run by solve_ivp: blade rhs {ta:.3f} s, SymPy lambdified {tb:.3f} s: {tb / ta:.1f}x")

    tp = median_time(lambda: blade.simulate("lag_flap"), 5)
    with tempfile.TemporaryDirectory() as d:
        tc = median_time(lambda: subprocess.run([args.blade_bin, "simulate", "--out", d], check=True, capture_output=True), 5)
        tn = median_time(lambda: subprocess.run([args.blade_bin, "simulate", "--plots=", "--out", d], check=True, capture_output=True), 5)
    print(f"paper run: blade.simulate {tp:.3f} s, CLI {tc:.3f} s (with plots), {tn:.3f} s (no plots): Python/CLI {tp / tn:.2f}")


if __name__ == "__main__":
    main()
