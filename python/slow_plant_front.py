"""A sweep's front against `codesign simulate`: every front point's design, read from the
point's own design.toml (which the sweep writes), simulated on the same plant gives the
sweep's FV; each point's design.ssv is a valid SSP parameter set (FMPy's reader, schema
validation on) holding the same 18 values. Issue 24's slow-plant acceptance runs it on the
full default sweep over the pythonfmu plant; python/rig_checks.py on a small one.

    python3 python/slow_plant_front.py CODESIGN OUT PLANT.fmu [PLANT FLAGS...]

OUT is the folder of `codesign pareto --plant PLANT.fmu --out OUT`. Prints one line per front
point and "N passed, N failed" last; exits 1 on any failure.
"""

import json
import os
import subprocess
import sys
import tempfile

from checks import front_points

# the sweep and simulate step the same FMUs from the same state: they agree to the last bits
TOLERANCE = 1e-12


def front_against_simulate(codesign, out, plant_args, tmp):
    """[(point, sweep FV, simulate FV or None, ssv problem or None)] for every front point."""
    from fmpy.ssp.ssd import read_ssv

    rows = []
    for p in [p for p in front_points(os.path.join(out, "pareto.json")) if p["nondominated"]]:
        point = os.path.join(out, "points", f"point_{p['point']:02}")
        sim = os.path.join(tmp, f"sim_{p['point']}")
        r = subprocess.run([codesign, "simulate", "--design", os.path.join(point, "design.toml"), "--out", sim] + plant_args, capture_output=True, text=True)
        fv = json.load(open(os.path.join(sim, "metrics.json")))["fv_um_s2"] if r.returncode == 0 else None
        try:
            # FMPy keeps each value as its text; parse it by the declared type
            parse = {"Integer": int, "Boolean": lambda t: t == "true", "Real": float}
            values = {q.name: parse[q.type](q.value) for q in read_ssv(os.path.join(point, "design.ssv"), validate=True).parameters}
            wrong = [k for k, v in p["design"].items() if values.get(k) != v]
            ssv = f"design.ssv differs at {wrong}" if wrong else None
        except Exception as e:  # FMPy's reader raises whatever the parser or the schema does
            ssv = f"design.ssv: {e}"
        rows.append((p, fv, ssv, r.stderr.strip()[-300:]))
    return rows


def main():
    codesign, out, plant = sys.argv[1:4]
    plant_args = ["--plant", plant] + sys.argv[4:]
    run = json.load(open(os.path.join(out, "run.json")))
    print(f"sweep: {run.get('designs evaluated')} designs evaluated in {run.get('sweep wall time [s]')} s on {run.get('evaluations on')}")
    passed = failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for p, fv, ssv, err in front_against_simulate(codesign, out, plant_args, tmp):
            rel = abs(fv - p["fv"]) / abs(p["fv"]) if fv is not None else float("inf")
            ok = rel <= TOLERANCE and ssv is None
            passed += ok
            failed += not ok
            got = f"simulate {fv:.6f}" if fv is not None else f"simulate failed: {err}"
            print(f"{'ok  ' if ok else 'FAIL'} point {p['point']:>2}: cost {p['cost_percent']:5.1f} %, sweep FV {p['fv']:.6f}, {got} um/s^2 (relative {rel:.1e}){'; ' + ssv if ssv else ''}")
    print(f"{passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
