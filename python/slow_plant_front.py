"""Issue 24's slow-plant acceptance: every front point of a sweep over another tool's plant FMU
equals `codesign simulate` of that design on the same plant (FV within 1e-9 relative; the
sweep's evaluation and simulate step the same FMUs from the same state, so they should agree
to the last bits).

    python3 python/slow_plant_front.py CODESIGN OUT PLANT.fmu

OUT is the folder of `codesign pareto --plant PLANT.fmu --out OUT` (pareto.json, run.json).
Prints one line per front point and "N passed, N failed" last; exits 1 on any failure.
"""

import json
import os
import subprocess
import sys
import tempfile

DESIGN_KEYS = [
    "i_act_f", "i_act_r", "b_sen_z", "b_sen_zdd", "b_cl_z", "b_cl_zdd",
    "kp_z_f", "ki_z_f", "kd_z_f", "kp_z_r", "ki_z_r", "kd_z_r",
    "kp_zdd_f", "ki_zdd_f", "kd_zdd_f", "kp_zdd_r", "ki_zdd_r", "kd_zdd_r",
]


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(v)


def main():
    exe, out, plant = sys.argv[1:4]
    run = json.load(open(os.path.join(out, "run.json")))
    front = [p for p in json.load(open(os.path.join(out, "pareto.json"))) if p["nondominated"]]
    print(f"sweep: {run.get('designs evaluated')} designs evaluated in {run.get('sweep wall time [s]')} s on {run.get('evaluations on')}")
    passed = failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for p in front:
            design = os.path.join(tmp, f"point_{p['point']}.toml")
            with open(design, "w") as f:
                for k in DESIGN_KEYS:
                    f.write(f"{k} = {toml_value(p['design'][k])}\n")
            sim = os.path.join(tmp, f"sim_{p['point']}")
            r = subprocess.run([exe, "simulate", "--plant", plant, "--design", design, "--out", sim], capture_output=True, text=True)
            if r.returncode != 0:
                failed += 1
                print(f"FAIL point {p['point']}: simulate exited {r.returncode}: {r.stderr.strip()[-300:]}")
                continue
            fv = json.load(open(os.path.join(sim, "metrics.json")))["fv_um_s2"]
            rel = abs(fv - p["fv"]) / abs(p["fv"])
            ok = rel <= 1e-9
            passed += ok
            failed += not ok
            print(f"{'ok  ' if ok else 'FAIL'} point {p['point']:>2}: cost {p['cost_percent']:5.1f} %, sweep FV {p['fv']:.6f}, simulate {fv:.6f} um/s^2 (relative {rel:.1e})")
    print(f"{passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
