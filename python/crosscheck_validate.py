"""FMPy's cross-check validation of the files `codesign crosscheck export DIR` writes: each
FMU simulated by FMPy with its _in.csv and _ref.opt settings, the result checked against the
master's _ref.csv with fmpy.cross_check.validate_result.

Usage: python python/crosscheck_validate.py DIR      (last line: 'N passed, N failed')
"""

import glob
import os
import sys

from fmpy import simulate_fmu
from fmpy.cross_check import validate_result
from fmpy.util import read_csv


def main():
    root = sys.argv[1]
    results = []
    for fmu in sorted(glob.glob(os.path.join(root, "fmi*", "*", "*.fmu"))):
        base = fmu[:-4]
        opts = dict(line.split(",", 1) for line in open(base + "_ref.opt").read().strip().splitlines())
        opts = {k.strip(): float(v) for k, v in opts.items()}
        ref = read_csv(base + "_ref.csv")
        inp = read_csv(base + "_in.csv") if os.path.exists(base + "_in.csv") else None
        interval = float(ref["time"][1] - ref["time"][0])
        res = simulate_fmu(fmu, fmi_type="CoSimulation", start_time=opts["StartTime"], stop_time=opts["StopTime"],
                           step_size=opts["StepSize"], output_interval=interval, input=inp, output=list(ref.dtype.names[1:]))
        problems = validate_result(res, ref, opts["StartTime"], opts["StopTime"])
        problems = [problems] if isinstance(problems, str) else list(problems or [])
        name = os.path.relpath(fmu, root)
        results.append(not problems)
        print(f"{'ok  ' if not problems else 'FAIL'} {name}: {'; '.join(problems) if problems else 'FMPy accepts the reference'}")
    passed = sum(results)
    print(f"{passed} passed, {len(results) - passed} failed")
    return 0 if results and passed == len(results) else 1


if __name__ == "__main__":
    sys.exit(main())
