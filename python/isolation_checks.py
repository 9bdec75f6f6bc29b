"""A sweep survives a plant FMU that crashes its host (process isolation, `pareto --isolate`).

The plant is python/crash_plant.py (pythonfmu): it segfaults, aborts, hangs or calls exit(0)
as soon as an actuator command exceeds 15 Nm, which the passive rig never reaches and active designs do.
For each mode a small sweep must finish (exit 0), list the failed designs in failed.csv with
the cause (SIGSEGV, SIGABRT, the watchdog, the exit and the FMI call it was in), print them in its log, and still report the
passive rig's FV at the 0 % cap. Without isolation the same sweep ends at the crash (128 + the
signal, a line naming the FMU call it happened in), which shows the FMU really crashes.

Usage: python python/isolation_checks.py CODESIGN CRASH_PLANT_FMU
Exits non-zero on any failure; the last line is 'N passed, N failed'.
"""

import csv
import os
import subprocess
import sys
import tempfile

from checks import check, finish

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SMALL = ["--method", "ga", "--hybrid", "0", "--caps", "2", "--population", "16", "--elite", "1", "--stall", "1", "--max-generations", "2", "--threads", "2", "--seed", "1"]





def system_file(tmp, fmu_dir, plant, mode):
    """The default system with the crash plant, its mode set as a start value."""
    text = open(os.path.join(ROOT, "examples", "default_system.toml")).read()
    for m in ("RoadDisturbance", "SuspensionController"):
        text = text.replace(f'"fmi2/{m}.fmu"', f'"{os.path.join(fmu_dir, "fmi2", m + ".fmu")}"')
    text = text.replace('"fmi2/SuspensionPlant.fmu"', f'"{plant}"\nstart = {{ mode = {mode} }}')
    path = os.path.join(tmp, f"crash_{mode}.toml")
    open(path, "w").write(text)
    return path


def sweep(codesign, out, extra):
    return subprocess.run([codesign, "pareto", "--out", out] + SMALL + extra, capture_output=True, text=True, timeout=900)


def main():
    codesign, plant = sys.argv[1], os.path.abspath(sys.argv[2])
    fmu_dir = os.path.join(ROOT, "target", "fmu")
    with tempfile.TemporaryDirectory() as tmp:
        cases = [
            ("segfault (--plant: isolated by default)", ["--plant", plant], "crashed (SIGSEGV) in DoStep of instance 'plant' of CrashPlant.fmu"),
            ("abort", ["--system", system_file(tmp, fmu_dir, plant, 2)], "crashed (SIGABRT) in DoStep of instance 'plant' of CrashPlant.fmu"),
            ("hang", ["--system", system_file(tmp, fmu_dir, plant, 3), "--eval-timeout", "5"], "watchdog"),
            ("exit(0) in DoStep", ["--system", system_file(tmp, fmu_dir, plant, 5)], "calling exit() in DoStep of instance 'plant' of CrashPlant.fmu"),
        ]
        for name, extra, cause in cases:
            out = os.path.join(tmp, name.split()[0])
            p = sweep(codesign, out, extra)
            check(f"{name}: the sweep finishes", p.returncode == 0, p.stderr.strip().splitlines()[-1] if p.returncode else "")
            failed_csv = os.path.join(out, "failed.csv")
            rows = list(csv.DictReader(open(failed_csv))) if os.path.exists(failed_csv) else []
            causes = {r["cause"] for r in rows}
            check(f"{name}: failed designs listed with the cause", rows and all(cause in c for c in causes), f"{len(rows)} in failed.csv: {sorted(causes)}")
            logged = [l for l in p.stderr.splitlines() if l.startswith("failed: design")]
            check(f"{name}: each failure in the log", len(logged) == len(rows) and rows, f"{len(logged)} log lines")
            table = os.path.join(out, "pareto.csv")
            first = next(csv.DictReader(open(table))) if os.path.exists(table) else {}
            fv = float(first.get("fv_um_s2", "nan"))
            check(f"{name}: the 0 % cap is the passive rig, FV from a real run", first.get("cost_percent") == "0.0" and 1e3 < fv < 1e6, f"FV {fv}")
        # a plant whose outputs turn NaN: the error blames it, not the controller that refuses them
        design = os.path.join(tmp, "loud.toml")
        with open(design, "w") as f:
            f.write("i_act_f = 3\ni_act_r = 3\nb_sen_zdd = true\nb_cl_zdd = true\nkp_zdd_f = 0.05\nkp_zdd_r = 0.05\n")
        p = subprocess.run([codesign, "simulate", "--system", system_file(tmp, fmu_dir, plant, 4), "--design", design, "--out", os.path.join(tmp, "nan")],
                           capture_output=True, text=True, timeout=300)
        last = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
        check("a plant whose outputs turn NaN: the error names the plant's output, not the controller refusing it",
              p.returncode != 0 and last.startswith("error: plant.") and " is NaN at t = " in last and "which it feeds, refused" in last, last[-300:])
        # exit(0) while being instantiated: the sweep (its worker) and simulate both fail,
        # naming the call, the instance and the FMU, not "exited with code 0"
        env = dict(os.environ, CRASH_PLANT_EXIT="instantiate")
        for label, args in [("pareto --plant (isolated workers)", ["pareto", "--out", os.path.join(tmp, "exits")] + SMALL), ("simulate", ["simulate", "--out", os.path.join(tmp, "exits_sim")])]:
            p = subprocess.run([codesign] + args + ["--plant", plant], capture_output=True, text=True, timeout=300, env=env)
            last = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
            check(f"an FMU that calls exit(0) in its instantiation, {label}: an error naming the call, the instance and the FMU",
                  p.returncode != 0 and "calling exit() in Instantiate of instance 'plant' of CrashPlant.fmu" in last, f"exit {p.returncode}: {last[-300:]}")
        p = sweep(codesign, os.path.join(tmp, "inproc"), ["--plant", plant, "--no-isolate"])
        last = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
        check("without isolation the same sweep ends at the FMU's segfault, 128 + 11, with a line naming the call, the instance and the FMU",
              p.returncode == 139 and "error: an FMU crashed (SIGSEGV) in DoStep of instance 'plant' of CrashPlant.fmu" in last, f"exit {p.returncode}: {last[-300:]}")
    finish()


if __name__ == "__main__":
    main()
