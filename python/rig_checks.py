"""Your rig, end to end (issue #14): the method on a plant FMU from another tool and on a plant
file, a catalogue of one's own, the validation on a second plant.

1. A sweep through the pythonfmu plant (its cubic spring on, k3 = 1e6), small GA, through the
   FMU path in isolated workers: every front point's FV equals `codesign simulate` of that
   point's design.toml on the same plant to 1e-12 relative, and its design.ssv holds the same
   values (python/slow_plant_front.py).
2. A native sweep on examples/plant_4state.json: the sweep re-simulates its front through the
   plant's exported FMUs (FMI 2.0 and 3.0) and prints the agreement, at most 1e-9.
3. A native sweep with the two-class example catalogue: every point's cost is the catalogue's
   (by hand) and its classes exist in it; its front re-verified through the FMUs with the
   catalogue as the controller's parameters.
4. `codesign validate` of a front on the pythonfmu plant: the table has every front point, the
   ratio is other / model, and the passive point changes by the cubic spring's few percent.

Usage: python python/rig_checks.py CODESIGN NONLINEAR_PLANT_FMU
Exits non-zero on any failure; the last line is 'N passed, N failed'.
"""

import csv
import json
import os
import subprocess
import sys
import tempfile
import tomllib

from checks import check, finish, front_points
from slow_plant_front import TOLERANCE, front_against_simulate

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
def small(caps=2, population=6, generations=2, seed=1):
    """A small GA: few caps, a small population, few generations."""
    g = ["--method", "ga", "--hybrid", "0", "--caps", str(caps), "--population", str(population), "--elite", "1", "--stall", "1", "--max-generations", str(generations)]
    return g + ["--threads", "2", "--seed", str(seed), "--quiet"]
CATALOGUE = os.path.join(ROOT, "examples", "catalogue_two_class.toml")





def run(codesign, args):
    p = subprocess.run([codesign] + args, capture_output=True, text=True, timeout=1800)
    if p.returncode:
        print(p.stdout[-2000:], p.stderr[-2000:])
    return p


def front(out):
    return [p for p in front_points(os.path.join(out, "pareto.json")) if p["nondominated"]]


def plant_fmu_sweep(codesign, plant, tmp):
    out = os.path.join(tmp, "rig_py")
    plant_args = ["--plant", plant, "--start", "k3=1e6"]
    # seed 3 finds active designs within 30 evaluations (3 s each)
    p = run(codesign, ["pareto", "--out", out] + small(3, 16, 3, seed=3) + plant_args)
    check("a sweep through the pythonfmu plant FMU (isolated workers)", p.returncode == 0, p.stdout.strip().splitlines()[-1] if p.returncode == 0 else p.stderr.strip()[-300:])
    if p.returncode:
        return
    check("its summary names the FMU path", "plant=" in p.stdout and "isolated" in p.stdout, p.stdout.strip().splitlines()[-1])
    rows = front_against_simulate(codesign, out, plant_args, tmp)
    worst = max((abs(fv - pt["fv"]) / pt["fv"] if fv is not None else float("inf") for pt, fv, _, _ in rows), default=float("inf"))
    check("every front FV equals codesign simulate of its point's design.toml on that plant", len(rows) >= 2 and worst <= TOLERANCE, f"{len(rows)} points, largest difference {worst:.1e} relative")
    bad = [s for _, _, s, _ in rows if s]
    check("every point's design.ssv is a valid SSP parameter set with its 18 values (FMPy, schema on)", not bad, "; ".join(bad)[:300])


def plant_file_sweep(codesign, tmp):
    out = os.path.join(tmp, "rig_4state")
    p = run(codesign, ["pareto", "--out", out, "--plant-file", os.path.join(ROOT, "examples", "plant_4state.json")] + small(3, 24, 4))
    lines = [l for l in p.stdout.splitlines() if l.startswith("verified:")]
    check("a native sweep on the 4-state plant file", p.returncode == 0 and "native (plant of 4 states)" in p.stdout, p.stdout.strip().splitlines()[-1] if p.stdout else p.stderr[-300:])
    check("its front re-simulated through its exported FMUs, FMI 2.0 and 3.0, within 1e-9", len(lines) == 2 and all("fmu-fmi" in l for l in lines), " | ".join(lines))


def catalogue_sweep(codesign, tmp):
    out = os.path.join(tmp, "rig_catalogue")
    p = run(codesign, ["pareto", "--out", out, "--catalogue", CATALOGUE] + small(3, 24, 4))
    check("a native sweep on the two-class catalogue, verified through the FMUs", p.returncode == 0 and p.stdout.count("verified:") == 2, p.stdout.strip().splitlines()[-1] if p.stdout else p.stderr[-300:])
    if p.returncode:
        return
    c = tomllib.load(open(CATALOGUE, "rb"))
    cost = lambda k: 0.0 if k == 0 else c["actuator"][k - 1]["cost"]
    full = 2 * max(a["cost"] for a in c["actuator"]) + c["sensor_z_cost"] + c["sensor_zdd_cost"] + 2 * c["loop_cost"]
    worst, classes_ok = 0.0, True
    for pt in front_points(os.path.join(out, "pareto.json")):
        d = pt["design"]
        raw = cost(d["i_act_f"]) + cost(d["i_act_r"]) + c["sensor_z_cost"] * d["b_sen_z"] + c["sensor_zdd_cost"] * d["b_sen_zdd"] + c["loop_cost"] * (d["b_cl_z"] + d["b_cl_zdd"])
        worst = max(worst, abs(100.0 * raw / full - pt["cost_percent"]))
        classes_ok &= d["i_act_f"] <= 2 and d["i_act_r"] <= 2 and pt["cost_percent"] <= pt["cap_percent"] + 1e-9
    check("every point's cost is the catalogue's, within its cap, with its classes", worst <= 1e-12 and classes_ok, f"largest cost difference {worst:.1e} %")


def validate(codesign, plant, tmp):
    # the front of the default sweep (the compare step runs it) or a small one of our own
    front_json = os.path.join(ROOT, "out", "pareto", "pareto.json")
    if not os.path.exists(front_json):
        small_out = os.path.join(tmp, "small_default")
        run(codesign, ["pareto", "--out", small_out, "--no-verify"] + small(3, 24, 3))
        front_json = os.path.join(small_out, "pareto.json")
    out = os.path.join(tmp, "validate")
    p = run(codesign, ["validate", "--front", front_json, "--plant", plant, "--start", "k3=1e6", "--out", out])
    check("codesign validate on the pythonfmu plant with its cubic spring on", p.returncode == 0, p.stdout.strip().splitlines()[-1] if p.returncode == 0 else p.stderr[-300:])
    if p.returncode:
        return
    rows = list(csv.DictReader(open(os.path.join(out, "validate.csv"))))
    points = [pt for pt in front_points(front_json) if pt["nondominated"]]
    ok_ratio = all(abs(float(r["ratio"]) - float(r["other_fv_um_s2"]) / float(r["model_fv_um_s2"])) < 1e-12 for r in rows)
    passive = next((r for r in rows if float(r["cost_percent"]) == 0.0), None)
    change = abs(float(passive["ratio"]) - 1.0) if passive else float("nan")
    check("its table has every front point, ratio = other / model", len(rows) == len(points) and ok_ratio, f"{len(rows)} rows for {len(points)} front points")
    check("the passive point changes by the spring's few percent (1 to 10 %)", 0.01 < change < 0.10, f"{100 * change:.2f} %")
    check("validate.md and validate.svg written", all(os.path.getsize(os.path.join(out, f)) > 200 for f in ("validate.md", "validate.svg")))


def main():
    codesign, plant = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    with tempfile.TemporaryDirectory() as tmp:
        plant_fmu_sweep(codesign, plant, tmp)
        plant_file_sweep(codesign, tmp)
        catalogue_sweep(codesign, tmp)
        validate(codesign, plant, tmp)
    finish()


if __name__ == "__main__":
    main()
