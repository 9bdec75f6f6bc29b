"""`codesign run` on every Modelica Reference FMU against FMPy's simulate_fmu.

For each FMU of the fixture set (FMI 1.0, 2.0 and 3.0) and each interface it has
(Co-Simulation, Model Exchange; FMI 1.0 has one FMU per interface), both tools simulate with the same start, stop and output interval and tight
tolerances (the master: Dopri5, or Rosenbrock for the stiff Roberts; FMPy: CVode). Checked:

1. every output FMPy records is in our CSV, whatever its type (arrays as `y[1]`, ...), on the
   same time grid, and agrees within 1e-4 of the signal's range (1e-4 of its size when it
   is constant);
2. Clocks (Scheduled Execution only) is refused with an error that says so;
3. BouncingBall in Model Exchange: the bounce times, recovered from the samples after each
   bounce (the flight is a parabola), within 1e-6 s of the analytic ones, and the height
   never below the floor beyond the event tolerance;
4. the exact stop time: VanDerPol with --stop-time 1 --step 0.3 (and 0.4) ends at 1.0; every
   Reference FMU with --stop-time 0.3 --step 0.02 ends at 0.3 (0.28 + 0.02 is past it);
   every ME FMU without continuous states gives the same table with each integrator;
5. StateSpace with its structural parameters changed in configuration mode (m = n = r = 2):
   two outputs, y = (1, 2)(e^t - 1), against the analytic solution. The shipped v0.0.41 binary
   cannot take any structural value (a bug in its setUInt64, see fixed_statespace): it is
   checked to give a clear error, and the test rebuilds it from its own sources with the one
   line fixed (needs a C compiler and cargo).

Usage: python python/reference_fmus.py CODESIGN [FIXTURES]
Exits non-zero on any failure; the last line is 'N passed, N failed'.
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import zipfile

import numpy as np
from fmpy import read_model_description, simulate_fmu

from checks import check, finish

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
FIXTURES = os.path.join(ROOT, "..", "shared", "fixtures", "reference-fmus")
RTOL = 1e-10  # both sides' integrators
AGREE = 1e-4  # of each signal's range

# model: (start, stop, output interval) for both tools; None keeps the default experiment's
CASES = {
    "BouncingBall": (0.0, 3.0, 0.01),
    "Dahlquist": (0.0, 10.0, 0.1),
    "VanDerPol": (0.0, 20.0, 0.01),
    "Feedthrough": (0.0, 2.0, 0.1),
    "Stair": (0.0, 10.0, 0.2),
    "Resource": (0.0, 1.0, 0.1),
    "StateSpace": (0.0, 10.0, 0.1),
    # stiff: the FMU's own Co-Simulation solver is explicit Euler with 1 ms steps
    "Roberts": (1e-5, 40.0, 0.5),
}





def fixture_fmus(fixtures, versions=(1, 2, 3)):
    """(version, model, interface, path) of every Reference FMU and interface it has: FMI 1.0
    keeps Co-Simulation and Model Exchange in separate FMUs (fmi1/cs, fmi1/me)."""
    for version in versions:
        folders = [("cs", "fmi1/cs"), ("me", "fmi1/me")] if version == 1 else [(None, f"fmi{version}")]
        for only, folder in folders:
            for name in sorted(os.listdir(os.path.join(fixtures, folder))):
                fmu = os.path.join(fixtures, folder, name)
                md = read_model_description(fmu)
                for interface, has in (("cs", md.coSimulation), ("me", md.modelExchange)):
                    if has and only in (None, interface):
                        yield version, name[:-4], interface, fmu


def run(codesign, args):
    """codesign run ARGS: (exit code, stdout, stderr)."""
    p = subprocess.run([codesign, "run"] + args, capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def table(text):
    """Our CSV as {column: array}; Booleans as 0/1."""
    lines = text.strip().splitlines()
    names = [n.strip('"') for n in lines[0].split(",")]
    rows = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    return {n: rows[:, j] for j, n in enumerate(names)}


def fmpy_columns(res):
    """FMPy's result as {column: array}, array variables split into `name[i]` columns."""
    out = {}
    for n in res.dtype.names:
        col = np.asarray(res[n], dtype=float)
        if col.ndim == 1:
            out[n] = col
        else:
            for idx in np.ndindex(col.shape[1:]):
                out[f"{n}[{','.join(str(i + 1) for i in idx)}]"] = col[(slice(None),) + idx]
    return out


def compare(label, ours, theirs, stop, event_atol=1e-9):
    """FMPy's rows against ours at the same times. Ours may have one more, the last: FMPy
    leaves out the stop time when the output grid misses it (ours ends there, the last step
    shortened) and, in Model Exchange, the event at which the FMU asked to terminate. Rows at
    events (two at one time) may differ in time by `event_atol`: each integrator locates an
    event to its own accuracy."""
    n, m = len(theirs["time"]), len(ours["time"])
    extra = m - n
    tt, to = np.asarray(theirs["time"]), np.asarray(ours["time"][:n])
    at_event = np.zeros(n, dtype=bool)
    twice = np.isclose(tt[1:], tt[:-1], rtol=0, atol=1e-12)
    at_event[1:] |= twice
    at_event[:-1] |= twice
    t_ok = extra in (0, 1) and len(to) == n and np.all(np.abs(to - tt) <= np.where(at_event, event_atol, 1e-9))
    detail = f"{m} rows, FMPy {n}; last t {ours['time'][-1]} vs {theirs['time'][-1]}"
    if extra == 1:
        detail += " (FMPy leaves out the last point)"
    check(f"{label}: same time grid", t_ok, detail)
    if not t_ok:
        return
    missing = [k for k in theirs if k not in ours]
    check(f"{label}: every output FMPy records is in the CSV", not missing, f"missing {missing}" if missing else f"{len(theirs) - 1} outputs")
    worst, where = 0.0, ""
    for k, want in theirs.items():
        if k == "time" or k not in ours:
            continue
        span = np.max(want) - np.min(want)
        scale = span if span > 0 else max(np.max(np.abs(want)), 1.0)
        err = np.max(np.abs(ours[k][:n] - want)) / scale
        if err > worst:
            worst, where = err, k
    check(f"{label}: agrees within {AGREE} of each signal's range", worst <= AGREE, f"worst {worst:.2e} ({where or 'all exact'})")


def case(codesign, fmu, version, model, interface):
    start, stop, step = CASES[model]
    solver = "rosenbrock" if model == "Roberts" else "dopri5"
    label = f"FMI {version}.0 {model} {interface.upper()}"
    args = [fmu, "--interface", interface, "--start-time", repr(start), "--stop-time", repr(stop), "--step", repr(step), "--tolerance", repr(RTOL)]
    if interface == "me":
        args += ["--solver", solver]
    if model == "Roberts" and interface == "cs":
        args[args.index("--stop-time") + 1] = "1.0"
        stop = 1.0
    rc, out, err = run(codesign, args)
    check(f"{label}: codesign run", rc == 0, err.strip().splitlines()[-1] if rc else "")
    if rc:
        return None
    ours = table(out)
    fmi_type = "CoSimulation" if interface == "cs" else "ModelExchange"
    # Model Exchange: both record a row before and one after every event (ours by default)
    res = simulate_fmu(fmu, fmi_type=fmi_type, start_time=start, stop_time=stop, output_interval=step, relative_tolerance=RTOL, solver="CVode", record_events=interface == "me")
    compare(label, ours, fmpy_columns(res), stop, event_atol=AGREE * (stop - start))
    if model == "Stair" and version == 1 and interface == "cs":
        # an FMI 1.0 slave has no way to end the simulation (2.0 added fmi2Terminated): both
        # tools step on to the stop time, where counter has passed its limit of 10
        t, c = ours["time"][-1], ours["counter"][-1]
        check(f"{label}: runs on to the stop time (FMI 1.0 cannot end it)", t == 10.0 and c == 11, f"last row t = {t}, counter = {c}")
    elif model == "Stair":
        # counter reaches 10 at t = 9 s and the FMU asks to terminate there
        t, c = ours["time"][-1], ours["counter"][-1]
        check(f"{label}: ends where the FMU terminates", t == 9.0 and c == 10 and "ended the simulation at t = 9" in err, f"last row t = {t}, counter = {c}")
    return ours


def bounces(codesign, fixtures):
    """Bounce times of BouncingBall (h0 = 1 m, g = 9.81 m/s^2, e = 0.7, v_min = 0.1 m/s)."""
    g, e, vmin = 9.81, 0.7, 0.1
    t1 = math.sqrt(2.0 / g)
    want, t, v = [t1], t1, g * t1
    while e * v >= vmin:
        v *= e
        t += 2 * v / g
        want.append(t)
    for version in (1, 2, 3):
        fmu = os.path.join(fixtures, "fmi1/me" if version == 1 else f"fmi{version}", "BouncingBall.fmu")
        rc, out, err = run(codesign, [fmu, "--interface", "me", "--stop-time", "3", "--step", "0.01", "--tolerance", "1e-10", "--output-variables", "h,v"])
        if rc:
            check(f"FMI {version}.0 BouncingBall ME bounces", False, err.strip())
            continue
        r = table(out)
        got = []
        for k in range(1, len(r["time"])):
            if r["v"][k - 1] < 0 < r["v"][k]:
                # back along the parabola from the sample after the bounce to h = 0
                hk, vk = r["h"][k], r["v"][k]
                tau = (-vk + math.sqrt(vk * vk + 2 * g * hk)) / g
                got.append(r["time"][k] - tau)
        # the last bounce stops the ball (v = 0): its time is where h reaches the floor for good
        rest = [k for k in range(len(r["time"])) if r["v"][k] == 0 and r["h"][k] < 1e-9 and r["time"][k] > 0]
        if rest:
            k = rest[0] - 1
            hk, vk = r["h"][k], r["v"][k]
            got.append(r["time"][k] + (vk + math.sqrt(vk * vk + 2 * g * hk)) / g)
        n = len(want) == len(got)
        worst = max((abs(a - b) for a, b in zip(got, want)), default=math.inf) if n else math.inf
        check(f"FMI {version}.0 BouncingBall ME: {len(want)} bounces within 1e-6 s of the analytic times", n and worst <= 1e-6, f"{len(got)} found, worst {worst:.1e} s")
        floor = np.min(r["h"])
        check(f"FMI {version}.0 BouncingBall ME: never below the floor", floor >= -1e-9, f"min h = {floor:.3e} m")
        tt = r["time"]
        pairs = [k for k in range(1, len(tt)) if tt[k] == tt[k - 1]]
        flips = [k for k in pairs if r["v"][k - 1] < 0 < r["v"][k] and abs(r["h"][k]) < 1e-9]
        check(f"FMI {version}.0 BouncingBall ME: a row before and one after each bounce, at its time (FMPy's record_events)",
              len(flips) == len(want) - 1 and len(pairs) >= len(flips), f"{len(pairs)} event pairs, {len(flips)} with v turning up at h = 0")
        rc, out, _ = run(codesign, [fmu, "--interface", "me", "--stop-time", "3", "--step", "0.01", "--no-event-rows"])
        plain = table(out)["time"] if rc == 0 else []
        check(f"FMI {version}.0 BouncingBall ME --no-event-rows: the plain grid", len(plain) == 301 and len(set(plain)) == 301, f"{len(plain)} rows")


def stop_time(codesign, fixtures):
    fmu = os.path.join(fixtures, "fmi3", "VanDerPol.fmu")
    for step, rows in (("0.3", 5), ("0.4", 4)):
        rc, out, err = run(codesign, [fmu, "--stop-time", "1", "--step", step])
        r = table(out) if rc == 0 else {"time": [math.nan]}
        t = r["time"]
        check(f"--stop-time 1 --step {step} ends at 1.0", rc == 0 and t[-1] == 1.0 and len(t) == rows, f"last t = {t[-1]}, {len(t)} rows")


def grid_ends_on_the_stop_time(codesign, fixtures):
    """`--stop-time 0.3 --step 0.02` on every Reference FMU (CS and ME): 0.28 + 0.02 is
    0.30000000000000004, past the stop time, so a constant step fails its last DoStep; each step
    is the difference of two communication points and the last ends on 0.3."""
    for version, model, interface, fmu in fixture_fmus(fixtures):
        if model in ("Clocks", "StateSpace"):
            continue  # Clocks is refused (Scheduled Execution); StateSpace: see structural()
        # the grid alone: no rows at events
        args = [fmu, "--interface", interface, "--start-time", "0", "--stop-time", "0.3", "--step", "0.02", "--no-event-rows"]
        rc, out, err = run(codesign, args)
        t = list(table(out)["time"]) if rc == 0 else []
        ok = rc == 0 and len(t) == 16 and t[-1] == 0.3 and all(abs(t[k] - 0.02 * k) < 1e-12 for k in range(16))
        check(f"FMI {version}.0 {model} ({interface}) --stop-time 0.3 --step 0.02: 16 rows, the last at 0.3", ok,
              f"exit {rc}, {len(t)} rows, last t = {t[-1] if t else None}; {err.strip()[:200]}")


def every_solver_without_states(codesign, fixtures):
    """Model Exchange FMUs without continuous states (Stair, Feedthrough, Resource) with each
    integrator: nothing to integrate, so every solver gives RK4's table exactly (the
    Rosenbrock solver used to panic on its empty Jacobian)."""
    for version, model, interface, fmu in fixture_fmus(fixtures):
        md = read_model_description(fmu)
        states = md.numberOfContinuousStates if version == 1 else len(md.derivatives)
        if interface != "me" or states or model in ("Clocks", "StateSpace"):
            continue
        outs = {}
        for solver in ("rk4", "dopri5", "rosenbrock"):
            rc, out, err = run(codesign, [fmu, "--interface", "me", "--solver", solver, "--stop-time", "1"])
            outs[solver] = out if rc == 0 else f"exit {rc}: {err.strip()[-200:]}"
        same = outs["rk4"].count("\n") > 1 and outs["rk4"] == outs["dopri5"] == outs["rosenbrock"]
        check(f"FMI {version}.0 {model} (ME, no states): rk4, dopri5 and rosenbrock give the same table", same,
              "; ".join(f"{k}: {v[:120]!r}" for k, v in outs.items() if v != outs["rk4"]))


def input_table(path, names, rows):
    """A `run --input` table: time, then `NAME_input` per name; `rows` of (time, values...)."""
    with open(path, "w") as f:
        f.write(",".join(['"time"'] + [f'"{n}_input"' for n in names]) + "\n")
        for r in rows:
            f.write(",".join(str(x) for x in r) + "\n")
    return path


def typed_inputs(codesign, fixtures):
    """Feedthrough's outputs follow its inputs: a table of Int8, UInt16, Boolean, Enumeration and
    Float32 inputs drives it (values hold until the next row), and --output-variables records a
    String and a Binary too."""
    names = ["Int8", "UInt16", "Boolean", "Enumeration", "Float32_discrete"]
    rows = [(0.0, -5, 7, "false", 1, 0.5), (0.5, 100, 65535, "true", 2, -1.25)]
    with tempfile.TemporaryDirectory() as tmp:
        table_csv = input_table(os.path.join(tmp, "in.csv"), names, rows)
        fmu = os.path.join(fixtures, "fmi3", "Feedthrough.fmu")
        outs = ",".join(f"{n}_output" for n in names) + ",String_output,Binary_output"
        rc, out, err = run(codesign, [fmu, "--stop-time", "1", "--step", "0.25", "--input", table_csv, "--output-variables", outs, "--start", "String_input=hi", "--start", "Binary_input=0aff"])
        if rc:
            check("Feedthrough driven by a typed input table", False, err.strip())
            return
        lines = out.strip().splitlines()
        cells = [l.split(",") for l in lines[1:]]
        want_row = lambda t: rows[1] if t >= 0.5 else rows[0]
        ok = len(cells) == 5
        for c in cells:
            w = want_row(float(c[0]))
            got = [int(c[1]), int(c[2]), c[3] == "1", int(c[4]), float(c[5])]
            ok &= got == [w[1], w[2], w[3] == "true", w[4], w[5]] and c[6] == '"hi"' and c[7] == "0aff"
        check("Feedthrough (FMI 3.0) driven by an Int8/UInt16/Boolean/Enumeration/Float32 table; String and Binary recorded", ok, f"{len(cells)} rows; last {lines[-1]}")


def typed_inputs_fmi1(codesign, fixtures):
    """FMI 1.0 Feedthrough (Co-Simulation and Model Exchange) driven by an Integer, Boolean
    (a C char in FMI 1.0), Enumeration and Real table, its String input set as a start value."""
    names = ["Int32", "Boolean", "Enumeration", "Float64_discrete"]
    rows = [(0.0, -5, "false", 1, 0.5), (0.5, 100000, "true", 2, -1.25)]
    with tempfile.TemporaryDirectory() as tmp:
        table_csv = input_table(os.path.join(tmp, "in.csv"), names, rows)
        outs = ",".join(f"{n}_output" for n in names) + ",String_output"
        for interface in ("cs", "me"):
            fmu = os.path.join(fixtures, "fmi1", interface, "Feedthrough.fmu")
            rc, out, err = run(codesign, [fmu, "--stop-time", "1", "--step", "0.25", "--input", table_csv, "--output-variables", outs, "--start", "String_input=hi"])
            lines = out.strip().splitlines() if rc == 0 else [err.strip()]
            cells = [l.split(",") for l in lines[1:]]
            ok = rc == 0 and len(cells) == 5
            for c in cells if ok else []:
                w = rows[1] if float(c[0]) >= 0.5 else rows[0]
                got = [int(c[1]), c[2] == "1", int(c[3]), float(c[4])]
                ok &= got == [w[1], w[2] == "true", w[3], w[4]] and c[5] == '"hi"'
            check(f"Feedthrough (FMI 1.0 {interface.upper()}) driven by an Integer/Boolean/Enumeration/Real table; String recorded", ok, f"{len(cells)} rows; last {lines[-1]}")


def clocks(codesign, fixtures):
    rc, out, err = run(codesign, [os.path.join(fixtures, "fmi3", "Clocks.fmu")])
    check("Clocks: refused, naming Scheduled Execution", rc != 0 and "Scheduled Execution" in err and "Clocks.fmu" in err, err.strip())


def fmi3_headers():
    """The FMI 3.0 headers of the fmi-sys crate the workspace builds with."""
    meta = json.loads(subprocess.run(["cargo", "metadata", "--format-version", "1"], cwd=ROOT, capture_output=True, text=True, check=True).stdout)
    sys_crate = next(p for p in meta["packages"] if p["name"] == "fmi-sys")
    return os.path.join(os.path.dirname(sys_crate["manifest_path"]), "fmi-standard3", "headers")


def fixed_statespace(fixtures, out, prefixed=False):
    """StateSpace rebuilt from the sources it ships, with its setUInt64 fixed: v0.0.41 (and
    the upstream main branch) moves the value index on before checking it, so that no count
    of values passes both its checks and no importer can set m, n or r. The one change:
    check the index after the move, not one further."""
    src = os.path.join(out, "src")
    with zipfile.ZipFile(os.path.join(fixtures, "fmi3", "StateSpace.fmu")) as z:
        z.extractall(src)
    model_c = os.path.join(src, "sources", "model.c")
    text = open(model_c).read()
    head, tail = text.split("Status setUInt64(", 1)
    body, rest = tail.split("\nStatus ", 1)
    assert body.count("ASSERT_NVALUES(1);") == 3, "StateSpace's setUInt64 changed upstream; revisit the fix"
    open(model_c, "w").write(head + "Status setUInt64(" + body.replace("ASSERT_NVALUES(1);", "ASSERT_NVALUES(0);") + "\nStatus " + rest)
    lib = os.path.join(src, "binaries", "x86_64-linux", "StateSpace.so")
    sources = [os.path.join(src, "sources", f) for f in ("fmi3Functions.c", "model.c", "cosimulation.c")]
    subprocess.run(["cc", "-shared", "-fPIC", "-O1", "-DFMI_VERSION=3"] + ([] if prefixed else ["-DDISABLE_PREFIX"]) + [ "-I", os.path.join(src, "sources"), "-I", fmi3_headers(), "-o", lib] + sources + ["-lm"], check=True)
    fmu = os.path.join(out, "StateSpace.fmu")
    with zipfile.ZipFile(fmu, "w") as z:
        for f in ("modelDescription.xml", "binaries/x86_64-linux/StateSpace.so"):
            z.write(os.path.join(src, f), f)
    return fmu


def structural(codesign, fixtures):
    """m = n = r = 2 in configuration mode: x' = x + u, y = x, x(0) = 0, u = (1, 2), so
    y = u (e^t - 1) (Co-Simulation: the FMU's Euler with 1 ms steps)."""
    starts = ["--start", "m=2", "--start", "n=2", "--start", "r=2", "--start", "A=1 0 0 1", "--start", "B=1 0 0 1", "--start", "C=1 0 0 1", "--start", "D=0 0 0 0"]
    shipped = os.path.join(fixtures, "fmi3", "StateSpace.fmu")
    rc, out, err = run(codesign, [shipped, "--stop-time", "1"] + starts)
    check("StateSpace v0.0.41: its setUInt64 error reported, naming the FMU and call", rc != 0 and "StateSpace.fmu" in err and "fmi3SetUInt64" in err, err.strip())
    with tempfile.TemporaryDirectory() as tmp:
        # built with the sources' default function-name prefix (StateSpace_fmi3...): nothing
        # the standard names is exported, which must be an error, not a crash
        rc, out, err = run(codesign, [fixed_statespace(fixtures, tmp, prefixed=True), "--stop-time", "1"])
        check("an FMU whose binary lacks the standard's functions: refused, naming them", rc == 2 and "does not export fmi3FreeInstance" in err and "panicked" not in err, err.strip()[:300])
    with tempfile.TemporaryDirectory() as tmp:
        fmu = fixed_statespace(fixtures, tmp)
        for interface in ("cs", "me"):
            rc, out, err = run(codesign, [fmu, "--interface", interface, "--stop-time", "1", "--step", "0.1", "--tolerance", "1e-10"] + starts)
            if rc:
                check(f"StateSpace (setUInt64 fixed) {interface.upper()} with m = n = r = 2", False, err.strip())
                continue
            r = table(out)
            cols = [k for k in r if k != "time"]
            want = {"y[1]": np.expm1(r["time"]), "y[2]": 2 * np.expm1(r["time"])}
            tol = 2e-3 if interface == "cs" else 1e-8
            e = max(np.max(np.abs(r[k] - w)) / np.max(np.abs(w)) for k, w in want.items()) if cols == list(want) else math.inf
            check(f"StateSpace (setUInt64 fixed) {interface.upper()} with m = n = r = 2: columns {cols}, y = u (e^t - 1)", e <= tol, f"relative error {e:.1e} (tolerance {tol})")


def without_outputs(codesign, fixtures):
    """VanDerPol with its outputs made local (as a Dymola pendulum declares none): run records
    its continuous states, as FMPy does, and says so."""
    import re
    import tempfile
    import zipfile
    src = os.path.join(fixtures, "fmi2", "VanDerPol.fmu")
    fmu = os.path.join(tempfile.mkdtemp(), "VanDerPol_no_outputs.fmu")
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(fmu, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode().replace('causality="output"', 'causality="local"')
                data = re.sub(r"<Outputs>.*?</Outputs>", "", text, flags=re.S).encode()
            zout.writestr(item, data)
    for interface in ("cs", "me"):
        label = f"FMI 2.0 VanDerPol without outputs {interface.upper()}"
        rc, out, err = run(codesign, [fmu, "--interface", interface, "--stop-time", "5", "--step", "0.05"])
        check(f"{label}: records its continuous states, with a note", rc == 0 and "has no outputs: its continuous states are recorded instead (x0, x1" in err, err.strip()[-200:])
        if rc:
            continue
        res = simulate_fmu(fmu, fmi_type="CoSimulation" if interface == "cs" else "ModelExchange", stop_time=5.0, output_interval=0.05, relative_tolerance=RTOL, solver="CVode", record_events=False)
        compare(label, table(out), fmpy_columns(res), 5.0)


def patched_feedthrough(fixtures, out, name, edits):
    """Feedthrough (FMI 2.0) rebuilt from the sources it ships with `edits` ((file, old, new),
    each `old` found once) into OUT/NAME.fmu, as another exporter's FMU might behave."""
    import zipfile
    src = os.path.join(out, name)
    with zipfile.ZipFile(os.path.join(fixtures, "fmi2", "Feedthrough.fmu")) as z:
        z.extractall(src)
    for file, old, new in edits:
        f = os.path.join(src, "sources", file)
        text = open(f).read()
        assert text.count(old) == 1, f"Feedthrough's {file} changed upstream: {old!r}"
        open(f, "w").write(text.replace(old, new))
    headers = os.path.join(os.path.dirname(fmi3_headers()), "..", "fmi-standard2", "headers")
    lib = os.path.join(src, "binaries", "linux64", "Feedthrough.so")
    subprocess.run(["cc", "-shared", "-fPIC", "-O1", "-DFMI_VERSION=2", "-DDISABLE_PREFIX", "-I", os.path.join(src, "sources"), "-I", headers, "-o", lib,
                    os.path.join(src, "sources", "all.c"), "-lm"], check=True)
    fmu = os.path.join(out, f"{name}.fmu")
    with zipfile.ZipFile(fmu, "w") as z:
        for f in ("modelDescription.xml", "binaries/linux64/Feedthrough.so"):
            z.write(os.path.join(src, f), f)
    return fmu


def null_environment(codesign, fixtures, out):
    """Feedthrough (FMI 2.0) rebuilt from its sources with two changes: its logger is called
    with a null componentEnvironment (as some exporters' FMUs do), and its DoStep refuses the
    step at t >= 0.5 s, logging why. The error codesign prints must carry that reason,
    attributed to the instance."""
    marker = "    BEGIN_FUNCTION(DoStep);\n"
    refuse = marker + '    if (currentCommunicationPoint >= 0.5) { logError(S, "the test refuses the step at t = %g", currentCommunicationPoint); CALL(Error); }\n'
    fmu = patched_feedthrough(fixtures, out, "NullEnvironment", [
        ("cosimulation.c", "comp->logger(comp->componentEnvironment, comp->instanceName,", "comp->logger(NULL, comp->instanceName,"),
        ("fmi2Functions.c", marker, refuse),
    ])
    rc, _, err = run(codesign, [fmu, "--stop-time", "1", "--step", "0.1"])
    check("an FMU logging with a null componentEnvironment: its reason for an error is shown, attributed to the instance",
          rc != 0 and "the test refuses the step at t = 0.5" in err and "null componentEnvironment" in err, err.strip()[-300:])


def terminate_fails(codesign, fixtures, out):
    """Feedthrough whose fmi2Terminate returns Error, logging why: the run is called terminated
    by the master at its end, and that error fails it (it used to be dropped), the rows kept."""
    marker = "    BEGIN_FUNCTION(Terminate)\n"
    fail = marker + '    logError(S, "the test refuses to terminate"); CALL(Error);\n'
    fmu = patched_feedthrough(fixtures, out, "TerminateFails", [("fmi2Functions.c", marker, fail)])
    csv = os.path.join(out, "terminate.csv")
    rc, _, err = run(codesign, [fmu, "--stop-time", "1", "--step", "0.1", "--output", csv])
    kept = os.path.exists(os.path.join(out, "terminate.partial.csv"))
    check("an FMU whose fmi2Terminate fails: the run fails naming the call and the FMU's reason, its rows kept as .partial.csv",
          rc != 0 and "fmi2Terminate returned Error" in err and "the test refuses to terminate" in err and kept and not os.path.exists(csv), err.strip()[-300:])


def prints_and_exits(codesign, fixtures, out):
    """Feedthrough's DoStep printing to stdout (every step), and one calling exit(0) at
    t = 0.5: the table on stdout stays a table (what the FMU prints goes to stderr), and an
    exit inside the FMU is an error, not a silent success."""
    marker = "    BEGIN_FUNCTION(DoStep);\n"
    say = marker + '    { extern int printf(const char *, ...); printf("garbage from the FMU\\n"); }\n'
    fmu = patched_feedthrough(fixtures, out, "Prints", [("fmi2Functions.c", marker, say)])
    rc, table_text, err = run(codesign, [fmu, "--stop-time", "1", "--step", "0.1"])
    rows = table_text.strip().splitlines()[1:]
    clean = rc == 0 and len(rows) == 11 and all(all(c.strip().lstrip("-").replace(".", "", 1).replace("e-", "", 1).isdigit() for c in r.split(",")) for r in rows)
    check("an FMU that prints on stdout: run's table on stdout stays a table, the FMU's text on stderr", clean and "garbage from the FMU" in err,
          f"exit {rc}; {table_text[:200]!r}")
    leave = marker + '    if (currentCommunicationPoint >= 0.5) { extern void exit(int); exit(0); }\n'
    fmu = patched_feedthrough(fixtures, out, "Exits", [("fmi2Functions.c", marker, leave)])
    rc, _, err = run(codesign, [fmu, "--stop-time", "1", "--step", "0.1"])
    check("an FMU that calls exit(0) in its DoStep: an error naming the call, the instance and its FMU, not exit 0",
          rc != 0 and "ended the process by calling exit() in DoStep of instance '" in err and "' of Exits.fmu" in err, f"exit {rc}: {err.strip()[-200:]}")


def hangs(codesign, fixtures, out):
    """Feedthrough whose DoStep never returns from t = 0.5 s: `run --timeout 2` ends with an
    error naming the FMU and the limit, its extraction folder removed."""
    import time
    marker = "    BEGIN_FUNCTION(DoStep);\n"
    spin = marker + "    if (currentCommunicationPoint >= 0.5) { volatile int forever = 1; while (forever) {} }\n"
    fmu = patched_feedthrough(fixtures, out, "Hangs", [("fmi2Functions.c", marker, spin)])
    t = time.time()
    p = subprocess.run([codesign, "run", fmu, "--stop-time", "1", "--step", "0.1", "--timeout", "2"], capture_output=True, text=True, timeout=120)
    took = time.time() - t
    left = [d for d in os.listdir(tempfile.gettempdir()) if d.startswith("codesign-") and os.path.exists(os.path.join(tempfile.gettempdir(), d, "binaries", "linux64", "Feedthrough.so"))]
    check("an FMU whose DoStep never returns: run --timeout 2 ends with an error naming it, in about 2 s, no folder left",
          p.returncode == 2 and "did not finish within --timeout 2 s" in p.stderr and "Hangs.fmu" in p.stderr and took < 20 and not left, f"exit {p.returncode} after {took:.1f} s: {p.stderr.strip()[-200:]}")


def crash_at_free(codesign, fixtures, out):
    """Feedthrough whose fmi2FreeInstance segfaults: the run's table is committed before the
    instances are freed, so the crash at teardown loses nothing, and the run ends with a line
    that says so, naming the call and the instance, and 128 + 11 (no death by the signal)."""
    old = "void fmi2FreeInstance(fmi2Component c) {\n"
    fmu = patched_feedthrough(fixtures, out, "CrashAtFree", [("fmi2Functions.c", old, old + "    *(volatile int *)0 = 0;\n")])
    csv = os.path.join(out, "free.csv")
    p = subprocess.run([codesign, "run", fmu, "--stop-time", "1", "--step", "0.1", "--output", csv], capture_output=True, text=True, timeout=120)
    rows = open(csv).read().strip().splitlines() if os.path.exists(csv) else []
    last = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
    check("an FMU that segfaults in fmi2FreeInstance: the finished table is in place (the crash comes after it), the crash said as such",
          p.returncode == 139 and len(rows) == 12 and "crashed (SIGSEGV) in FreeInstance of instance 'Feedthrough' of CrashAtFree.fmu" in last and "results were written" in last,
          f"exit {p.returncode}, {len(rows)} lines in {csv}: {last[-300:]}")


def main():
    codesign = sys.argv[1]
    fixtures = sys.argv[2] if len(sys.argv) > 2 else FIXTURES
    for version, model, interface, fmu in fixture_fmus(fixtures):
        if model != "Clocks":
            case(codesign, fmu, version, model, interface)
    clocks(codesign, fixtures)
    typed_inputs(codesign, fixtures)
    typed_inputs_fmi1(codesign, fixtures)
    bounces(codesign, fixtures)
    stop_time(codesign, fixtures)
    grid_ends_on_the_stop_time(codesign, fixtures)
    every_solver_without_states(codesign, fixtures)
    without_outputs(codesign, fixtures)
    null_environment(codesign, fixtures, tempfile.mkdtemp())
    terminate_fails(codesign, fixtures, tempfile.mkdtemp())
    prints_and_exits(codesign, fixtures, tempfile.mkdtemp())
    crash_at_free(codesign, fixtures, tempfile.mkdtemp())
    hangs(codesign, fixtures, tempfile.mkdtemp())
    structural(codesign, fixtures)
    finish()


if __name__ == "__main__":
    main()
