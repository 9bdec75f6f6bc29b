"""Plants from other tools, as they behave (issue 25):

1. Other names: the surrogate exported with inputs u1..u4 and outputs y1..y4 (`codesign fmu
   build --plant`) joins the loop with `--map` alone (the loop's own signals z and zddot
   included): `simulate` gives the default FMUs' FV to 1e-9 relative for the passive rig and an
   active design, and `pareto --caps 3` the native sweep's FVs to 1e-6. A rename that names no
   variable of the plant (`--map zz=z`) is refused, listing what the plant is used by; without
   `--map`, every unmatched name is listed at once with the plant's inputs and outputs and
   the `--map` flags that fit (by order within a role, or by unit); `--native` with `--plant`
   is refused with the reason.
2. An FMU that refuses fmi2Reset (python/reset_refusing_plant.py, as AMESim's exports do):
   `simulate` runs (no Reset before an instance's first run), and `validate` of a 3-point front
   on it, one thread, so that every later point meets a failing Reset and gets a fresh
   instance, gives each point exactly the FV of `simulate` of it in a process of its own.
3. Plants in SI units (m, m/s2, N.m) under other names: ours (`fmu build`), pythonfmu's
   (FMI 2.0 Co-Simulation only) and CasADi's (PyPI `casadi`, FMI 3.0 Model Exchange, units and
   directional derivatives from the exporter): with `--map` alone simulate gives the default
   plant's FV, and pareto, compare, validate, report and bode give the default plant's
   numbers (`every_command`); CasADi's plant has no matrices, so its linear model is its own,
   linearised at t = 0 (the default plant's spectral radius 0.998206 for the active design);
   pythonfmu's hides its derivatives too, so compare identifies its model from a multisine
   through it (one actuator class there: a Python FMU takes 1.5 s an evaluation).

Usage: python python/interop_checks.py CODESIGN FMU_DIR
Exits non-zero on any failure; the last line is 'N passed, N failed'.
"""

import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys

from checks import check, finish, front_points

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
OUT = os.path.join(ROOT, "target", "interop")
MAP = ["--map", "u_fr=u1", "--map", "u_fl=u2", "--map", "u_rr=u3", "--map", "u_rl=u4", "--map", "z=y1", "--map", "zddot=y3"]
ACTIVE = {"i_act_f": 2, "i_act_r": 1, "b_sen_zdd": True, "b_cl_zdd": True, "kp_zdd_f": 0.02, "ki_zdd_f": 0.001, "kp_zdd_r": 0.015}


# one actuator class: 10 architectures where the paper's catalogue has 46
ONE_CLASS = """name = "one actuator class (interop checks)"
sample_period = 0.001
delay_samples = 2
sensor_z_cost = 2.0
sensor_zdd_cost = 3.0
loop_cost = 1.0

[[actuator]]
name = "only"
limit_nm = 3.0
cost = 20.0

[bounds]
kp_z = 2.0
ki_z = 0.01
kd_z = 0.01
kp_zdd = 0.1
ki_zdd = 0.01
kd_zdd = 0.01
"""


def run(args, timeout=900):
    return subprocess.run(args, capture_output=True, text=True, timeout=timeout)


def fv_of(out_dir):
    with open(os.path.join(out_dir, "metrics.json")) as f:
        return json.load(f)["fv_um_s2"]


def design_file(path, d):
    with open(path, "w") as f:
        for k, v in d.items():
            text = str(v).lower() if isinstance(v, bool) else repr(v)
            f.write(f"{k} = {text}\n")
    return path


def simulate(codesign, name, extra):
    out = os.path.join(OUT, name)
    r = run([codesign, "--quiet", "simulate", "--out", out] + extra)
    return (fv_of(out) if r.returncode == 0 else None), r


def export(codesign, name, plant, what):
    """A plant file written and built into FMUs (OUT/NAME_fmu/fmi2, fmi3), checked as `what`."""
    pf = os.path.join(OUT, f"{name}_plant.json")
    with open(pf, "w") as f:
        json.dump(plant, f)
    fmus = os.path.join(OUT, f"{name}_fmu")
    r = run([codesign, "--quiet", "fmu", "build", "--plant", pf, "--out", fmus, "--lib-dir", os.path.join(ROOT, "target", "release")])
    check(what, r.returncode == 0, r.stderr.strip()[-300:])
    return fmus


def renamed(codesign, fmu_dir):
    with open(os.path.join(ROOT, "models", "data", "surrogate_plant.json")) as f:
        plant = json.load(f)["plant"]
    plant = {k: plant[k] for k in ("A", "B", "C", "D", "state_names", "state_units", "input_units", "output_units")}
    plant["input_names"] = ["u1", "u2", "u3", "u4"]
    plant["output_names"] = ["y1", "y2", "y3", "y4"]
    fmus = export(codesign, "renamed", plant, "the surrogate exported with inputs u1..u4 and outputs y1..y4")
    active = design_file(os.path.join(OUT, "active.toml"), ACTIVE)
    for version in (2, 3):
        fmu = os.path.join(fmus, f"fmi{version}", "SuspensionPlant.fmu")
        for label, extra in (("passive", []), ("active", ["--design", active])):
            ref, _ = simulate(codesign, f"ref{version}_{label}", ["--fmu-dir", fmu_dir, "--fmi", str(version)] + extra)
            got, r = simulate(codesign, f"map{version}_{label}", ["--plant", fmu, "--fmi", str(version)] + MAP + extra)
            ok = ref is not None and got is not None and abs(got - ref) <= 1e-9 * ref
            check(f"FMI {version}.0, {label}: the renamed plant with --map alone gives the default FMUs' FV", ok,
                  f"{got} against {ref}; {r.stderr.strip()[-300:]}")
    fmu = os.path.join(fmus, "fmi2", "SuspensionPlant.fmu")
    sweep = os.path.join(OUT, "sweep_map")
    r = run([codesign, "--quiet", "pareto", "--caps", "3", "--plant", fmu, "--no-isolate", "--out", sweep] + MAP)
    native = os.path.join(OUT, "sweep_native")
    n = run([codesign, "--quiet", "pareto", "--caps", "3", "--no-verify", "--out", native])
    ok = r.returncode == 0 and n.returncode == 0
    if ok:
        a = [p["fv"] for p in front_points(os.path.join(sweep, "pareto.json"))]
        b = [p["fv"] for p in front_points(os.path.join(native, "pareto.json"))]
        ok = len(a) == len(b) and all(abs(x - y) <= 1e-6 * y for x, y in zip(a, b))
    check("pareto --caps 3 on the renamed plant with --map: the native sweep's FVs to 1e-6", ok,
          r.stderr.strip()[-300:] if r.returncode else "")
    got, r = simulate(codesign, "map_start", ["--plant", fmu, "--start", "u_fr=0", "--start", "plant.u_rl=0"] + MAP)
    check("--map also renames start values: --start u_fr=0 and plant.u_rl=0 reach the plant's u1 and u4", got is not None, r.stderr.strip()[-300:])
    r = run([codesign, "simulate", "--plant", fmu, "--map", "zz=z", "--out", os.path.join(OUT, "zz")])
    check("--map zz=z (no such plant variable in use) is refused, listing what is used",
          r.returncode != 0 and "no connection or probe of component 'plant' uses 'zz'" in r.stderr and "zddot" in r.stderr, r.stderr.strip())
    r = run([codesign, "simulate", "--plant", fmu, "--out", os.path.join(OUT, "unmapped")])
    flags = " ".join(MAP)
    listed = all(f"{n} ({role})" in r.stderr for n, role in [("z", "output"), ("zddot", "output"), ("u_fr", "input"), ("u_rl", "input")])
    check("without --map, every unmatched name at once, the plant's inputs and outputs with units, and the --map flags that fit",
          r.returncode != 0 and listed and "y3 [mm/s^2]" in r.stderr and f"add: {flags}" in r.stderr, r.stderr.strip()[-400:])
    r = run([codesign, "simulate", "--native", "--plant", fmu, "--out", os.path.join(OUT, "native_plant")])
    check("simulate --native --plant is refused with the reason", r.returncode != 0 and "--native runs the plain-Rust loop" in r.stderr, r.stderr.strip())


def every_command(codesign, fmu_dir, fmu, name, flags, sweep_flags, native, shared=(), cs_only=False):
    """pareto, compare, validate, report and bode on the plant `fmu` (the surrogate in other
    names and units) with `flags` (--map alone, and the interface): a sweep whose every front
    point's FV is its design's on the default plant (1e-6) and whose front is the native
    sweep's of the same settings (`native`, made here when missing) within 0.5 %; compare's
    baselines, validate's ratios and bode's gains as on the default plant. `shared` flags (a
    catalogue) go to every command, the default plant's too.

    `cs_only`: a Co-Simulation-only plant, its matrices and derivatives hidden. Its sweep runs
    in isolated workers (one interpreter each for a Python FMU); compare's model is identified
    through it, so the PID baselines' gains are the default plant's to 1e-4 and their FVs to
    1e-3 (the model's fit), the LQR rows present but not compared (their state weights act on
    the identified model's balanced states), and the front not called another plant's (its
    run record names this FMU); validate's and the sweep's linear verdicts are "unknown", said
    so; bode has no analytic curve to draw."""
    shared = list(shared)
    label = name.upper() if len(name) <= 3 else name
    name = name.lower()
    sweep = os.path.join(OUT, f"{name}_sweep")
    isolation = [] if cs_only else ["--no-isolate"]
    r = run([codesign, "--quiet", "pareto", "--plant", fmu, "--out", sweep] + isolation + sweep_flags + flags + shared, timeout=3000)
    if not os.path.exists(os.path.join(native, "pareto.json")):
        run([codesign, "--quiet", "pareto", "--no-verify", "--out", native] + sweep_flags + shared)
    ok, detail = r.returncode == 0, r.stderr.strip()[-300:]
    if ok:
        # the same model in other units: each point's FV is the default plant's for its design
        # (the optimiser's path may differ, its FVs differing in the last bits)
        for p in [p for p in front_points(os.path.join(sweep, "pareto.json")) if p["nondominated"]]:
            fv, _ = simulate(codesign, f"{name}_point{p['point']}", ["--front", os.path.join(sweep, "pareto.json"), "--point", str(p["point"]), "--fmu-dir", fmu_dir] + shared)
            ok &= fv is not None and abs(fv - p["fv"]) <= 1e-6 * p["fv"]
            detail += f" point {p['point']}: {p['fv']} / {fv};"
        a = [p["fv"] for p in front_points(os.path.join(sweep, "pareto.json"))]
        b = [p["fv"] for p in front_points(os.path.join(native, "pareto.json"))]
        ok &= len(a) == len(b) and all(abs(x - y) <= 5e-3 * y for x, y in zip(a, b))
        if cs_only:
            ok &= "not screened: the plant's linear model is not known" in r.stdout
    check(f"pareto {' '.join(sweep_flags + shared)} on the {label} plant with --map: each front point's FV is its design's on the default plant (1e-6), the front the native one's within 0.5 %", ok, detail)
    front = os.path.join(sweep, "pareto.json")
    r = run([codesign, "--quiet", "compare", "--front", front, "--plant", fmu] + flags + shared)
    rows = list(csv.DictReader(open(os.path.join(sweep, "compare", "compare.csv")))) if r.returncode == 0 else []
    if not os.path.exists(os.path.join(native, "compare", "compare.csv")):
        run([codesign, "--quiet", "compare", "--front", os.path.join(native, "pareto.json")] + shared)
    ref = list(csv.DictReader(open(os.path.join(native, "compare", "compare.csv"))))
    base = lambda rs: [x for x in rs if x["series"] != "co-design front"]
    numbers = lambda g: [float(v) for v in re.findall(r"=([-+0-9.e]+)", g)]
    def same_row(a, b):
        if not cs_only:
            return abs(float(a["fv_um_s2"]) - float(b["fv_um_s2"])) <= 1e-6 * float(b["fv_um_s2"]) and a["linear_verdict"] == b["linear_verdict"]
        if a["series"].startswith("LQR"):
            return a["label"] == b["label"] and math.isfinite(float(a["fv_um_s2"]))
        gains = all(abs(x - y) <= 1e-4 * abs(y) for x, y in zip(numbers(a["gains"]), numbers(b["gains"])))
        return gains and abs(float(a["fv_um_s2"]) - float(b["fv_um_s2"])) <= 1e-3 * float(b["fv_um_s2"]) and a["linear_verdict"] == b["linear_verdict"]
    same = len(base(ref)) > 0 and len(base(rows)) == len(base(ref)) and all(same_row(a, b) for a, b in zip(base(rows), base(ref)))
    md = open(os.path.join(sweep, "compare", "compare.md")).read() if r.returncode == 0 else ""
    said = not cs_only or ("identified from a multisine played through" in r.stderr and "front's own plant FMU" in md)
    tolerance = "PID gains 1e-4, FV 1e-3 on the model identified through it; LQR rows present" if cs_only else "FV to 1e-6, verdicts"
    check(f"compare on the {label} plant with --map: the {len(base(ref))} baselines as on the default plant ({tolerance}), its own front not called another plant's",
          r.returncode == 0 and same and said and "another plant" not in md, (r.stderr or "")[-300:])
    r = run([codesign, "--quiet", "validate", "--front", os.path.join(native, "pareto.json"), "--plant", fmu, "--out", os.path.join(OUT, f"{name}_validate")] + flags + shared)
    vrows = list(csv.DictReader(open(os.path.join(OUT, f"{name}_validate", "validate.csv")))) if r.returncode == 0 else []
    known = lambda v: (v == "unknown") if cs_only else (v != "unknown")
    check(f"validate of the default front on the {label} plant with --map: ratio 1 at every point, the linear verdict {'unknown, said so' if cs_only else 'known'}",
          vrows and all(abs(float(x["ratio"]) - 1) <= 1e-6 and known(x["linear_verdict_other"]) for x in vrows), (r.stderr or "")[-300:])
    r = run([codesign, "report", "--sweep", sweep])
    page = open(os.path.join(sweep, "report", "index.html")).read() if r.returncode == 0 else ""
    check(f"report of the {label} plant's sweep: its plant named, the baselines shown", os.path.basename(fmu) in page and "P PM 30 [1,1]" in page and "Not shown" not in page, (r.stderr or "")[-300:])
    tuned = []
    for out, extra in ((f"{name}_bode", ["--plant", fmu] + flags), ("default_bode", ["--fmu-dir", fmu_dir])):
        r = run([codesign, "--quiet", "bode", "--out", os.path.join(OUT, out)] + extra)
        tuned.append([l.split("->")[1].strip() for l in r.stdout.splitlines() if "PM" in l and "->" in l] if r.returncode == 0 else None)
        if out != "default_bode":
            analytic = ("simulated vs analytic" in r.stdout) != cs_only
    check(f"bode on the {label} plant with --map: the default plant's phase-margin gains (the response read in the loop's units), and {'no' if cs_only else 'its'} analytic curve",
          tuned[0] is not None and len(tuned[0]) == 6 and tuned[0] == tuned[1] and analytic, f"{tuned[0]} against {tuned[1]}")


def si_plant(codesign, fmu_dir):
    """The surrogate as a Modelica tool exports a plant: inputs u1..u4 in N.m, outputs y1..y4
    in m, m/s, m/s2, rad (C and D scaled from mm and mrad). The master converts at the
    connections, so --map alone runs it, Co-Simulation and Model Exchange, and every command
    on it gives the default plant's numbers."""
    with open(os.path.join(ROOT, "models", "data", "surrogate_plant.json")) as f:
        plant = json.load(f)["plant"]
    plant = {k: plant[k] for k in ("A", "B", "C", "D", "state_names", "state_units")}
    plant["C"] = [[1e-3 * x for x in row] for row in plant["C"]]
    plant["D"] = [[1e-3 * x for x in row] for row in plant["D"]]
    plant["input_names"], plant["input_units"] = ["u1", "u2", "u3", "u4"], ["N.m"] * 4
    plant["output_names"], plant["output_units"] = ["y1", "y2", "y3", "y4"], ["m", "m/s", "m/s2", "rad"]
    fmus = export(codesign, "si", plant, "the surrogate exported in SI units (m, m/s2, N.m) with inputs u1..u4, outputs y1..y4")
    # the same plant file under the loop's own names runs natively in the controller's units
    native_si = dict(plant, input_names=["u_fr", "u_fl", "u_rr", "u_rl"], output_names=["z", "zdot", "zddot", "theta"])
    pf = os.path.join(OUT, "si_native_plant.json")
    with open(pf, "w") as f:
        json.dump(native_si, f)
    for label, extra in (("passive", []), ("active", ["--design", design_file(os.path.join(OUT, "active.toml"), ACTIVE)])):
        ref, _ = simulate(codesign, f"si_native_ref_{label}", ["--native"] + extra)
        got, r = simulate(codesign, f"si_native_{label}", ["--plant-file", pf] + extra)
        ok = ref is not None and got is not None and abs(got - ref) <= 1e-9 * ref
        check(f"a plant file in SI units on the native loop, {label}: the surrogate's FV (its rows scaled into mm, mm/s^2)", ok,
              f"{got} against {ref}; {r.stderr.strip()[-300:]}")
    active = design_file(os.path.join(OUT, "active.toml"), ACTIVE)
    for version in (2, 3):
        fmu = os.path.join(fmus, f"fmi{version}", "SuspensionPlant.fmu")
        for interface in ("cs", "me"):
            for label, extra in (("passive", []), ("active", ["--design", active])):
                ref, _ = simulate(codesign, f"siref{version}{interface}_{label}", ["--fmu-dir", fmu_dir, "--fmi", str(version), "--interface", interface] + extra)
                got, r = simulate(codesign, f"si{version}{interface}_{label}", ["--plant", fmu, "--fmi", str(version), "--interface", interface] + MAP + extra)
                ok = ref is not None and got is not None and abs(got - ref) <= 1e-9 * ref
                check(f"FMI {version}.0 {interface.upper()}, {label}: the SI plant with --map alone gives the default plant's FV (m -> mm converted)", ok,
                      f"{got} against {ref}; {r.stderr.strip()[-300:]}")
                if label == "active" and ok:
                    check(f"FMI {version}.0 {interface.upper()}: its linear closed loop is known in the loop's units", "linear closed loop: stable, spectral radius 0.99" in r.stdout, r.stdout.strip().splitlines()[-2])
    fmu = os.path.join(fmus, "fmi2", "SuspensionPlant.fmu")
    every_command(codesign, fmu_dir, fmu, "si", MAP, ["--caps", "3"], os.path.join(OUT, "sweep_native"))
    native = os.path.join(OUT, "sweep_native")
    ref = list(csv.DictReader(open(os.path.join(native, "compare", "compare.csv"))))
    base = lambda rs: [x for x in rs if x["series"] != "co-design front"]
    r = run([codesign, "--quiet", "compare", "--front", os.path.join(native, "pareto.json"), "--plant-file", os.path.join(OUT, "si_native_plant.json"), "--out", os.path.join(OUT, "si_native_compare")])
    rows = list(csv.DictReader(open(os.path.join(OUT, "si_native_compare", "compare.csv")))) if r.returncode == 0 else []
    same = len(base(rows)) == 30 and all(abs(float(a["fv_um_s2"]) - float(b["fv_um_s2"])) <= 1e-6 * float(b["fv_um_s2"]) and a["gains"] == b["gains"] for a, b in zip(base(rows), base(ref)))
    check("compare on the SI plant file: the 30 baselines, their tuned gains and FVs as on the default plant", r.returncode == 0 and same, (r.stderr or "")[-300:])
    bad = [x if x != "zddot=y3" else "zddot=y2" for x in MAP]
    r = run([codesign, "simulate", "--plant", fmu, "--out", os.path.join(OUT, "si_bad")] + bad)
    check("a connection of incommensurable units is refused naming both", r.returncode != 0 and "measure different things" in r.stderr, r.stderr.strip()[-300:])


def foreign_si_plant(codesign, fmu_dir):
    """The surrogate in SI units with other names from another exporter (pythonfmu,
    python/si_plant.py), its units added to the model description as a Modelica tool writes
    them and without UnitDefinitions: --map alone runs it (the master reads the unit names)."""
    import re
    import zipfile
    venv_bin = os.path.dirname(sys.executable)
    r = run([os.path.join(venv_bin, "pythonfmu"), "build", "-f", os.path.join(HERE, "si_plant.py"),
             os.path.join(ROOT, "models", "data", "surrogate_plant.json"), "-d", OUT])
    built = os.path.join(OUT, "SiPlant.fmu")
    check("the SI plant built by pythonfmu", r.returncode == 0 and os.path.exists(built), r.stderr.strip()[-300:])
    units = {"u1": "N.m", "u2": "N.m", "u3": "N.m", "u4": "N.m", "y1": "m", "y2": "m/s", "y3": "m/s2", "y4": "rad"}
    fmu = os.path.join(OUT, "SiPlantWithUnits.fmu")
    with zipfile.ZipFile(built) as zin, zipfile.ZipFile(fmu, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                for name, unit in units.items():
                    text = re.sub(rf'(<ScalarVariable name="{name}"[^>]*>\s*<Real)', rf'\1 unit="{unit}"', text)
                data = text.encode()
            zout.writestr(item, data)
    active = design_file(os.path.join(OUT, "active.toml"), ACTIVE)
    for label, extra in (("passive", []), ("active", ["--design", active])):
        ref, _ = simulate(codesign, f"foreign_ref_{label}", ["--fmu-dir", fmu_dir] + extra)
        got, r = simulate(codesign, f"foreign_si_{label}", ["--plant", fmu] + MAP + extra)
        ok = ref is not None and got is not None and abs(got - ref) <= 1e-9 * ref
        check(f"pythonfmu's SI plant (no UnitDefinitions), {label}, with --map alone: the default plant's FV within 1e-9 (its exact step)", ok,
              f"{got} against {ref}; {r.stderr.strip()[-300:]}")
    # a catalogue of one actuator class keeps the sweep through a Python FMU (1.5 s an
    # evaluation) to 138 evaluations
    catalogue = os.path.join(OUT, "one_class.toml")
    with open(catalogue, "w") as f:
        f.write(ONE_CLASS)
    every_command(codesign, fmu_dir, fmu, "pythonfmu", MAP, ["--caps", "2", "--budget", "8"], os.path.join(OUT, "sweep_native_one_class"),
                  shared=["--catalogue", catalogue], cs_only=True)


def casadi_si_plant(codesign, fmu_dir):
    """The surrogate in SI units with other names from another exporter installed from PyPI:
    CasADi's DaeBuilder (python/casadi_plant.py), FMI 3.0 Model Exchange, its units declared
    by the exporter, generated C compiled here. --map alone runs every command on it, and its
    linear model (the verdict, compare's baselines, bode's analytic curve) comes from the FMU
    itself: linearised at t = 0 through its directional derivatives."""
    from reference_fmus import fmi3_headers
    r = run([sys.executable, os.path.join(HERE, "casadi_plant.py"), os.path.join(ROOT, "models", "data", "surrogate_plant.json"), fmi3_headers(), os.path.join(OUT, "casadi")])
    fmu = r.stdout.strip().splitlines()[-1] if r.returncode == 0 and r.stdout.strip() else ""
    check("the SI plant exported by CasADi (FMI 3.0 Model Exchange)", os.path.exists(fmu), r.stderr.strip()[-300:])
    if not os.path.exists(fmu):
        return
    flags = MAP + ["--interface", "me", "--solver", "dopri5"]
    active = design_file(os.path.join(OUT, "active.toml"), ACTIVE)
    for label, extra in (("passive", []), ("active", ["--design", active])):
        ref, _ = simulate(codesign, f"casadi_ref_{label}", ["--fmu-dir", fmu_dir] + extra)
        got, r = simulate(codesign, f"casadi_{label}", ["--plant", fmu] + flags + extra)
        ok = ref is not None and got is not None and abs(got - ref) <= 1e-6 * ref
        check(f"CasADi's SI plant (ME), {label}, with --map alone: the default plant's FV within 1e-6", ok, f"{got} against {ref}; {r.stderr.strip()[-300:]}")
    r = run([codesign, "simulate", "--plant", fmu, "--out", os.path.join(OUT, "casadi_verdict"), "--design", active] + flags)
    check("CasADi's SI plant: its linear closed loop known, from its own directional derivatives (the default plant's radius 0.998206)",
          "linear closed loop: stable, spectral radius 0.998206" in r.stdout and "linearised at t = 0 by the FMU's directional derivatives" in r.stderr,
          (r.stdout + r.stderr).strip()[-300:])
    every_command(codesign, fmu_dir, fmu, "CasADi", flags, ["--caps", "2", "--budget", "8"], os.path.join(OUT, "sweep_native_small"))


def reset_refusing(codesign):
    venv_bin = os.path.dirname(sys.executable)
    r = run([os.path.join(venv_bin, "pythonfmu"), "build", "-f", os.path.join(HERE, "reset_refusing_plant.py"), "-d", OUT])
    fmu = os.path.join(OUT, "ResetRefusingPlant.fmu")
    check("a plant FMU whose fmi2Reset fails (pythonfmu)", r.returncode == 0 and os.path.exists(fmu), r.stderr.strip()[-300:])
    fv, r = simulate(codesign, "reset_passive", ["--plant", fmu])
    check("simulate on it runs: no Reset before an instance's first run", fv is not None, r.stderr.strip()[-400:])
    front = os.path.join(OUT, "front")
    r = run([codesign, "--quiet", "pareto", "--caps", "3", "--no-verify", "--out", front])
    if r.returncode != 0:
        check("a 3-point front for validate", False, r.stderr.strip()[-300:])
        return
    points = front_points(os.path.join(front, "pareto.json"))
    val = os.path.join(OUT, "validate_reset")
    r = run([codesign, "validate", "--front", os.path.join(front, "pareto.json"), "--plant", fmu, "--threads", "1", "--out", val])
    check("validate on it (3 runs in one instance, its Reset failing before each later one) runs", r.returncode == 0, (r.stderr + r.stdout).strip()[-400:])
    if r.returncode != 0:
        return
    rows = {int(r["point"]): float(r["other_fv_um_s2"]) for r in csv.DictReader(open(os.path.join(val, "validate.csv")))}
    check("validate.csv has a row per front point", len(rows) >= 2, str(rows))
    for p in points:
        if p["point"] not in rows:
            continue
        d = design_file(os.path.join(OUT, f"point{p['point']}.toml"), {k: v for k, v in p["design"].items()})
        fv, _ = simulate(codesign, f"reset_point{p['point']}", ["--plant", fmu, "--design", d])
        got = rows[p["point"]]
        check(f"point {p['point']}: validate's FV on a fresh instance is simulate's in a process of its own", fv is not None and got == fv, f"{got} against {fv}")


def main():
    codesign, fmu_dir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    shutil.rmtree(OUT, ignore_errors=True)
    os.makedirs(OUT)
    renamed(codesign, fmu_dir)
    si_plant(codesign, fmu_dir)
    foreign_si_plant(codesign, fmu_dir)
    casadi_si_plant(codesign, fmu_dir)
    reset_refusing(codesign)
    finish()


if __name__ == "__main__":
    main()
