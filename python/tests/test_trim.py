"""`blade.trim` and `blade.loads` (the optimised library in the wheel) on the shipped rotor, and the
CLI's files against them.

The four-bladed `articulated_rotor_aero` on its held hub, trimmed in forward flight with the
multiblade flapping of its blades (the tip-path plane perpendicular to the shaft) and momentum
inflow, has the controls of the single blade `flap_blade_aero` (a separately derived model of the
same blade) trimmed with the blade's own first harmonics; its hub then carries only multiples of
4/rev, its mean vertical force is its thrust, and the harmonics are NumPy's FFT of the loads'
time histories. A hub-moment trim (zero mean roll and pitch moments) meets its targets.
"""

import json
import os
import pathlib
import subprocess

import numpy as np

import blade

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("BLADE_BIN", str(ROOT / "target" / "debug" / "blade"))

SETS = dict(e_h=0.4, cutout=0.2, cd0=0.01, mu=0.3, theta_tw=-0.14, gamma_lock=7.0)
CONTROLS = ["theta_0", "theta_1c", "theta_1s"]


def test_rotor_on_held_hub_trims_like_its_blade():
    one = blade.trim("flap_blade_aero", controls=CONTROLS, thrust_coefficient=0.005, flapping={"beta": 0}, inflow="momentum", **SETS)
    rotor = blade.trim("articulated_rotor_aero", controls=CONTROLS, thrust_coefficient=0.005, flapping={"beta": 0}, inflow="momentum", **SETS)
    for name in CONTROLS + ["lambda_i"]:
        assert abs(one["unknowns"][name] - rotor["unknowns"][name]) < 1e-8, (name, one["unknowns"], rotor["unknowns"])
    assert one["steady_state"] == rotor["steady_state"] == "orbit"
    loads = rotor["loads"]
    assert loads["loads"] == ["x_h", "y_h", "z_h", "phi_h", "theta_h", "psi_h"]
    assert abs(loads["harmonics"]["z_h"]["0"] - loads["thrust"]) < 1e-6 * loads["thrust"]
    for name, unit in zip(loads["loads"], loads["units"]):
        h = loads["harmonics"][name]
        scale = loads["thrust"] * (1.0 if unit == "N" else 8.18)
        for k in range(1, 13):
            amplitude = np.hypot(h[f"{k}c"], h[f"{k}s"])
            if k % 4:
                assert amplitude < 1e-8 * scale, (name, k, amplitude)
    # The harmonics are the time histories' Fourier coefficients (NumPy's FFT of the samples).
    for name in loads["loads"]:
        v = loads["values"][name]
        f = np.fft.rfft(v) / len(v)
        h = loads["harmonics"][name]
        assert abs(h["0"] - f[0].real) <= 1e-9 * np.max(np.abs(v))
        for k in range(1, 13):
            assert abs(h[f"{k}c"] - 2 * f[k].real) <= 1e-9 * np.max(np.abs(v)) and abs(h[f"{k}s"] + 2 * f[k].imag) <= 1e-9 * np.max(np.abs(v)), (name, k)


def test_hub_moment_trim_zeroes_the_moments():
    out = blade.trim("articulated_rotor_aero", controls=CONTROLS, thrust_coefficient=0.005, loads={"phi_h": 0.0, "theta_h": 0.0}, **SETS)
    h = out["loads"]["harmonics"]
    assert abs(h["phi_h"]["0"]) < 1e-6 * out["thrust"] and abs(h["theta_h"]["0"]) < 1e-6 * out["thrust"]
    names = [t["name"] for t in out["targets"]]
    assert names == ["C_T", "phi_h load", "theta_h load"]
    # Zero mean hub moments is not zero flapping: the coned blades' 1/rev in-plane forces at their
    # height add a mean moment that the flapping through the offset hinges balances.
    flapped = blade.trim("articulated_rotor_aero", controls=CONTROLS, thrust_coefficient=0.005, flapping={"beta": 0}, **SETS)
    assert abs(flapped["loads"]["harmonics"]["phi_h"]["0"]) > 1e3 * abs(h["phi_h"]["0"])


def test_cli_trim_and_loads_write_what_python_returns(tmp_path):
    args = ["--controls", "theta_0", "--thrust-coefficient", "0.006", "--inflow", "momentum", "--set", "mu=0"]
    r = subprocess.run([BIN, "trim", *args, "--out", str(tmp_path / "t")], capture_output=True, text=True, env={**os.environ, "BLADE_MODEL_PATH": ""})
    assert r.returncode == 0, r.stderr
    cli = json.loads((tmp_path / "t" / "trim.json").read_text())
    py = blade.trim(controls=["theta_0"], thrust_coefficient=0.006, inflow="momentum", mu=0.0)
    assert cli["unknowns"] == py["unknowns"]
    assert (tmp_path / "t" / "loads.csv").exists() and (tmp_path / "t" / "hub_moments.svg").exists()
    r = subprocess.run([BIN, "loads", "--set", "mu=0.2", "--set", "theta_1s=-0.05", "--out", str(tmp_path / "l")], capture_output=True, text=True, env={**os.environ, "BLADE_MODEL_PATH": ""})
    assert r.returncode == 0, r.stderr
    cli = json.loads((tmp_path / "l" / "loads.json").read_text())
    py = blade.loads(mu=0.2, theta_1s=-0.05)
    assert cli["harmonics"] == py["harmonics"]
    assert "4/rev" in r.stdout


def test_propulsive_trim_balances_weight_and_drag_and_its_power():
    """Free flight: collective, cyclics and the shaft's angle of attack for a weight and a drag with
    the tip-path plane perpendicular to the shaft. Without profile drag the shaft power is the
    classical induced plus parasite power, ``P = T v_i + D V`` (the energy method; the section force
    does no work on the air but its drag, `docs/validation.md`)."""
    weight, drag, mu = 60e3, 3e3, 0.15
    out = blade.trim(controls=CONTROLS + ["alpha_s"], weight=weight, drag=drag, tilt="alpha_s", flapping={"beta": 0}, inflow="momentum", mu=mu, cd0=0.0)
    u, h = out["unknowns"], out["loads"]["harmonics"]
    alpha, big_h, thrust = u["alpha_s"], h["x_h"]["0"], h["z_h"]["0"]
    assert alpha < 0  # tilted forward to propel
    assert abs(thrust * np.cos(alpha) - big_h * np.sin(alpha) - weight) < 1e-8 * weight
    assert abs(-(big_h * np.cos(alpha) + thrust * np.sin(alpha)) - drag) < 1e-8 * weight
    omega, radius = 27.0, 8.18
    power = -omega * h["psi_h"]["0"]
    induced = thrust * u["lambda_i"] * omega * radius
    parasite = drag * mu * omega * radius
    assert abs(power - induced - parasite) < 1e-9 * power, (power, induced, parasite)
