"""Cross-checks of our FMUs in FMPy (an independent FMI importer).

1. fmpy's validate_fmu finds no problem in any of the six archives;
2. the plant's step response in FMPy equals the analytic response of its matrices
   (scipy's expm): 1e-9 relative in Co-Simulation with 1 ms steps, 1e-6 in Model Exchange
   with CVode.

Usage: python python/fmpy_checks.py [FMU_DIR]   (default: target/fmu)
Exits non-zero on any failure; the last line is 'N passed, N failed'.
"""

import json
import os
import sys

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
from scipy.linalg import expm

from checks import check, finish

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
MODELS = ["SuspensionPlant", "SuspensionController", "RoadDisturbance"]
OUTPUTS = ["z", "zdot", "zddot", "theta"]
U_STEP = {"u_fr": 1.0, "u_fl": 0.0, "u_rr": -0.5, "u_rl": 0.25}





def plant_matrices():
    with open(os.path.join(ROOT, "models", "data", "surrogate_plant.json")) as f:
        p = json.load(f)["plant"]
    return [np.array(p[k], dtype=float) for k in ("A", "B", "C", "D")]


def analytic(times):
    """y(t) = C A^-1 (e^{At} - I) B u for x(0) = 0 and a constant u (A is invertible)."""
    A, B, C, D = plant_matrices()
    u = np.array([U_STEP[k] for k in ("u_fr", "u_fl", "u_rr", "u_rl")])
    Ainv = np.linalg.inv(A)
    n = A.shape[0]
    return np.array([C @ Ainv @ (expm(A * t) - np.eye(n)) @ B @ u + D @ u for t in times])


def max_rel_err(res, want):
    err = 0.0
    for j, name in enumerate(OUTPUTS):
        scale = np.max(np.abs(want[:, j]))
        err = max(err, np.max(np.abs(res[name] - want[:, j])) / scale)
    return err


def main():
    fmu_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "fmu")
    for v in (2, 3):
        for m in MODELS:
            path = os.path.join(fmu_dir, f"fmi{v}", f"{m}.fmu")
            problems = validate_fmu(path)
            check(f"fmpy validate fmi{v}/{m}.fmu", not problems, "No problems found" if not problems else "; ".join(problems))

    for v in (2, 3):
        path = os.path.join(fmu_dir, f"fmi{v}", "SuspensionPlant.fmu")
        common = dict(start_values=U_STEP, stop_time=2.0, output=OUTPUTS, output_interval=1e-3)
        cs = simulate_fmu(path, fmi_type="CoSimulation", step_size=1e-3, **common)
        err = max_rel_err(cs, analytic(cs["time"]))
        check(f"FMI {v} CS step response vs analytic (1 ms steps)", err < 1e-9, f"max relative error {err:.2e}")
        me = simulate_fmu(path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, **common)
        err = max_rel_err(me, analytic(me["time"]))
        check(f"FMI {v} ME step response vs analytic (CVode)", err < 1e-6, f"max relative error {err:.2e}")

    finish()


if __name__ == "__main__":
    sys.exit(main())
