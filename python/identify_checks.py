"""The identification step end to end (issue #15), against references it does not compute itself.

1. Round trip: `codesign excite` records a disjoint multisine through our surrogate plant FMU
   with 40 dB of measurement noise; `codesign identify` fits an order-4 model; `codesign fmu
   build --plant` makes it a plant FMU; `codesign bode` measures that FMU; its response is
   compared with the true plant's, computed here from models/data/surrogate_plant.json
   (scipy's matrix exponential for the zero-order hold): u -> zddot within 0.5 dB and 5 deg
   over 1-100 Hz on every channel, u -> z over 1-20 Hz (above it z falls below the noise).
   The FV of three designs on the identified FMU within 1 % of the true plant's.
2. Cross-check: a dedicated experiment with the same multisine on all four inputs (60 dB
   noise); its FRF u(all four) -> zddot per line with numpy (periods averaged, Y/U), against
   the identified model's sampled FRF (from plant.json, scipy): within 0.5 dB and 5 deg.
3. nfoursid (a time-domain N4SID from PyPI) on the same data: how its model compares (no
   threshold; reported).
4. The pythonfmu plant with its cubic spring on (k3 = 1e6) and off, driven hard: a stable model
   each time, the fit reported, and the nonlinearity visible in it (cost above the noise).
   `--criterion pem` (time-domain prediction error) on the same data: as good, and its
   one-step prediction error equal to the noise excite added.
5. Bad data files: one clear error line each, naming the file and what is wrong.

Usage: python python/identify_checks.py CODESIGN FMU_DIR PYFMU_PLANT
"""

import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.linalg import expm

from checks import check, finish

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TS = 1e-3




def run(*args, ok=True):
    p = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=1800)
    if ok and p.returncode != 0:
        print(p.stdout + p.stderr)
        raise SystemExit(f"FAIL: {' '.join(map(str, args))} exited {p.returncode}")
    return p


def sampled(a, b, c, d, f_hz):
    """C (zI - Ad)^-1 Bd + D of the zero-order-hold plant, p x m per frequency."""
    n, m = b.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n], aug[:n, n:] = a * TS, b * TS
    e = expm(aug)
    ad, bd = e[:n, :n], e[:n, n:]
    return [c @ np.linalg.solve(np.exp(2j * np.pi * f * TS) * np.eye(n) - ad, bd) + d for f in f_hz]


def matrices(plant):
    return [np.array(plant[k], dtype=float).reshape(len(plant[k]), -1) for k in "ABCD"]


def true_plant():
    """The surrogate's z and zddot rows (the outputs identified)."""
    p = json.load(open(os.path.join(ROOT, "models", "data", "surrogate_plant.json")))["plant"]
    a, b, c, d = matrices(p)
    rows = [p["output_names"].index("z"), p["output_names"].index("zddot")]
    return a, b, c[rows], d[rows]


def worst(g, h):
    r = np.asarray(g) / np.asarray(h)
    return float(np.max(np.abs(20 * np.log10(np.abs(r))))), float(np.max(np.abs(np.degrees(np.angle(r)))))


def bode_rows(path):
    import csv

    rows = {}
    for r in csv.DictReader(open(path)):
        rows.setdefault((r["channel"], r["output"]), []).append((float(r["f_hz"]), float(r["simulated_db"]), float(r["simulated_deg"])))
    return rows


def round_trip(codesign, fmu_dir, tmp):
    exp = os.path.join(tmp, "exp.csv")
    run(codesign, "excite", "--plant", os.path.join(fmu_dir, "fmi2", "SuspensionPlant.fmu"), "--snr-db", 40, "--out", exp)
    # into target/out: the test command's SVG check reads figure4.svg back with the others
    id_dir = os.path.join(ROOT, "target", "out", "identify")
    p = run(codesign, "identify", exp, "--order", 4, "--out", id_dir)
    out = p.stdout
    print(out.strip())
    check("identify's output in a log has no carriage return (no progress bar off a terminal)", "\r" not in out + p.stderr)
    plant_json = os.path.join(id_dir, "plant.json")
    check("identify wrote the plant file, its report and Figure 4", all(os.path.exists(os.path.join(id_dir, f)) for f in ["plant.json", "identify.md", "frf.csv", "figure4.svg"]))
    run(codesign, "fmu", "build", "--plant", plant_json, "--out", os.path.join(tmp, "idfmu"), "--lib-dir", os.path.join(ROOT, "target", "release"))
    id_fmu = os.path.join(tmp, "idfmu", "fmi2", "SuspensionPlant.fmu")
    run(codesign, "bode", "--plant", id_fmu, "--fmin", 1, "--fmax", 100, "--points", 60, "--out", os.path.join(tmp, "bode"))
    rows = bode_rows(os.path.join(tmp, "bode", "bode.csv"))
    a, b, c, d = true_plant()
    weights = {"u_fr": [1, 0, 0, 0], "u_fl": [0, 1, 0, 0], "u_rr": [0, 0, 1, 0], "u_rl": [0, 0, 0, 1], "all": [1, 1, 1, 1]}
    for out_name, i, top in [("zddot", 1, 100.0), ("z", 0, 20.0)]:
        err = (0.0, 0.0)
        for ch, w in weights.items():
            pts = [r for r in rows[(ch, out_name)] if r[0] <= top]
            f = [r[0] for r in pts]
            h = [(g @ np.array(w, dtype=float))[i] for g in sampled(a, b, c, d, f)]
            meas = [10 ** (r[1] / 20) * np.exp(1j * np.radians(r[2])) for r in pts]
            e = worst(meas, h)
            err = (max(err[0], e[0]), max(err[1], e[1]))
        check(f"identified plant FMU vs the true plant, u -> {out_name}, every channel, 1-{top:g} Hz, within 0.5 dB / 5 deg", err[0] < 0.5 and err[1] < 5.0, f"{err[0]:.3f} dB, {err[1]:.3f} deg")
    designs = {
        "passive": "",
        "zddot PI, class 1": "i_act_f = 1\ni_act_r = 1\nb_sen_zdd = true\nb_cl_zdd = true\nkp_zdd_f = 0.02\nkp_zdd_r = 0.02\nki_zdd_f = 0.001\nki_zdd_r = 0.001\n",
        "z PD, class 2": "i_act_f = 2\ni_act_r = 2\nb_sen_z = true\nb_cl_z = true\nkp_z_f = 0.5\nkp_z_r = 0.4\nkd_z_f = 0.005\nkd_z_r = 0.004\n",
    }
    for name, text in designs.items():
        path = os.path.join(tmp, name.split()[0] + ".toml")
        open(path, "w").write(text)
        fv = []
        for plant in [[], ["--plant", id_fmu]]:
            line = run(codesign, "simulate", "--design", path, *plant, "--out", os.path.join(tmp, "sim")).stdout.strip().splitlines()[-1]
            fv.append(float(line.split()[2]))
        rel = abs(fv[1] / fv[0] - 1)
        check(f"FV of the {name} design on the identified FMU within 1 % of the true plant's", rel < 0.01, f"{fv[1]:.1f} vs {fv[0]:.1f} um/s^2 ({100 * rel:.3f} %)")
    pem_check(codesign, exp, tmp)
    return exp, json.load(open(plant_json))


def pem_check(codesign, exp, tmp):
    """--criterion pem on the same data: the model as good, and its one-step prediction error
    the white noise excite added (K ~ 0 for white noise; sd from excite's own line)."""
    out = run(codesign, "identify", exp, "--order", 4, "--criterion", "pem", "--out", os.path.join(tmp, "pem")).stdout
    line = [l for l in out.splitlines() if l.startswith("prediction error")][0]
    rms = {kv.split()[0]: float(kv.split()[1]) for kv in line.split("one-step error rms ")[1].split(", ")}
    ident = json.load(open(os.path.join(tmp, "pem", "plant.json")))
    a, b, c, d = matrices(ident)
    ta, tb, tc, td = true_plant()
    f = np.arange(1.0, 100.5, 0.5)
    e = worst([g[1] for g in sampled(a, b, c, d, f)], [g[1] for g in sampled(ta, tb, tc, td, f)])
    check("--criterion pem: u -> zddot within 0.5 dB / 5 deg of the true plant over 1-100 Hz", e[0] < 0.5 and e[1] < 5.0, f"{e[0]:.3f} dB, {e[1]:.3f} deg")
    sd = {}
    for l in run(codesign, "excite", "--plant", os.path.join(ROOT, "target", "fmu", "fmi2", "SuspensionPlant.fmu"), "--snr-db", 40,
                 "--out", os.path.join(tmp, "again.csv")).stdout.splitlines():
        if "noise sd" in l:
            sd[l.split(":")[0].strip()] = float(l.split("noise sd ")[1].split()[0])
    ratio = max(abs(rms[o] / sd[o] - 1) for o in sd)
    check("--criterion pem: the one-step prediction error is the added white noise (within 5 %)", ratio < 0.05,
          ", ".join(f"{o} {rms[o]:.4e} vs {sd[o]:.4e}" for o in sd))


def cross_check(codesign, fmu_dir, tmp, ident):
    same = os.path.join(tmp, "same.csv")
    run(codesign, "excite", "--layout", "same", "--fmin", 1, "--fmax", 100, "--period", 1, "--periods", 11, "--seed", 2, "--snr-db", 60,
        "--plant", os.path.join(fmu_dir, "fmi2", "SuspensionPlant.fmu"), "--out", same)
    data = np.genfromtxt(same, delimiter=",", names=True)
    names = data.dtype.names
    u = data[names[1]]
    y = data[[n for n in names if n.startswith("zddot")][0]]
    period = 1000
    per_u = np.fft.fft(u[period:].reshape(-1, period), axis=1).mean(axis=0)
    per_y = np.fft.fft(y[period:].reshape(-1, period), axis=1).mean(axis=0)
    k = np.arange(1, 101)
    g_np = per_y[k] / per_u[k]
    a, b, c, d = matrices(ident)
    zdd = ident["output_names"].index("zddot")
    g_id = [(g @ np.ones(4))[zdd] for g in sampled(a, b, c, d, k * 1.0)]
    e = worst(g_id, g_np)
    check("identified model vs numpy's FRF u(all four) -> zddot of a separate experiment, 1-100 Hz, within 0.5 dB / 5 deg", e[0] < 0.5 and e[1] < 5.0, f"{e[0]:.3f} dB, {e[1]:.3f} deg on 100 lines")


def nfoursid_report(exp):
    try:
        import pandas as pd
        from nfoursid.nfoursid import NFourSID
    except ImportError as err:
        check("nfoursid is installed", False, str(err))
        return
    df = pd.read_csv(exp)
    df.columns = [c.split(" [")[0] for c in df.columns]
    ins, outs = ["u_fr", "u_fl", "u_rr", "u_rl"], ["z", "zddot"]
    # nfoursid takes a full SVD of a (samples x samples) matrix: 60,000 samples would need
    # 27 GiB, so it gets the first 5 s (5,000 samples, 190 MB)
    samples = 5000
    n4 = NFourSID(df[ins + outs].iloc[:samples], output_columns=outs, input_columns=ins, num_block_rows=10)
    n4.subspace_identification()
    ss, _ = n4.system_identification(rank=4)
    poles = np.linalg.eigvals(ss.a)
    a, b, c, d = true_plant()
    f = np.arange(1.0, 100.5, 1.0)
    truth = sampled(a, b, c, d, f)
    g = [ss.c @ np.linalg.solve(np.exp(2j * np.pi * x * TS) * np.eye(4) - ss.a, ss.b) + ss.d for x in f]
    e = worst([x[1, 0] for x in g], [x[1, 0] for x in truth])
    detail = f"on the first {samples} samples (all {len(df)} would need a {len(df)}^2 SVD): largest |pole| {np.max(np.abs(poles)):.5f} ({'stable' if np.max(np.abs(poles)) < 1 else 'UNSTABLE'}); u_fr -> zddot vs the true plant, 1-100 Hz: {e[0]:.2f} dB, {e[1]:.1f} deg"
    print(f"nfoursid (time-domain N4SID, 10 block rows, order 4) on the same data: {detail}")
    check("nfoursid ran on the data (its model reported, no threshold)", True, detail)


def cubic_spring(codesign, pyfmu, tmp):
    """20 Nm peaks below 20 Hz move the body by millimetres, where k3 z^3 is a few percent of
    the linear spring: the linear model is then stable but leaves more than the noise, and with
    the order chosen the verdict says no linear model explains the record."""
    cost, verdicts = {}, {}
    for k3 in ["0", "1e6"]:
        exp = os.path.join(tmp, f"nl{k3}.csv")
        run(codesign, "excite", "--plant", pyfmu, "--start", f"k3={k3}", "--snr-db", 40, "--amplitude", 20, "--fmax", 20, "--out", exp)
        # pythonfmu writes no units: given on the command line (a plant file names every unit)
        units = ["--units", "u_fr=Nm,u_fl=Nm,u_rr=Nm,u_rl=Nm,z=mm,zddot=mm/s^2"]
        out = run(codesign, "identify", exp, "--order", 4, *units, "--out", os.path.join(tmp, f"nl{k3}")).stdout
        chosen = run(codesign, "identify", exp, *units, "--out", os.path.join(tmp, f"nl{k3}_chosen")).stdout
        verdicts[k3] = [l for l in chosen.splitlines() if l.startswith("verdict: ")]
        p = json.load(open(os.path.join(tmp, f"nl{k3}", "plant.json")))
        poles = np.linalg.eigvals(np.array(p["A"]))
        cost[k3] = float(out.split("cost per degree of freedom ")[1].split()[0])
        fits = [l.strip() for l in out.splitlines() if "fit" in l and ":" in l]
        check(f"the pythonfmu plant, k3 = {k3}: a stable continuous model", np.max(poles.real) < 0,
              f"slowest pole {np.max(poles.real):.3f} 1/s, cost per degree of freedom {cost[k3]:.2f}; " + " | ".join(f.split(";")[0] for f in fits))
    check("the cubic spring shows in the fit: the linear model leaves more than the noise with k3 = 1e6, only the noise with k3 = 0",
          cost["0"] < 1.5 < 5 < cost["1e6"], f"cost per degree of freedom {cost['0']:.2f} vs {cost['1e6']:.2f}")
    check("the verdict in words, the order chosen: k3 = 1e6 not explained by any linear model up to order 10, k3 = 0 only noise left",
          any("NOT explained by a linear time-invariant model at any order tried (1 to 10" in v for v in verdicts["1e6"])
          and any("only noise left" in v for v in verdicts["0"]), f"{verdicts}")


def bad_files(codesign, exp, tmp):
    lines = open(exp).read().splitlines()
    cases = {}
    l = lines[:]
    l[500] = ",".join(l[500].split(",")[:-1] + ["nan"])
    cases["NaN"] = (l, ["501", "zddot", "NaN"])
    l = lines[:]
    del l[1000]
    cases["non-uniform time"] = (l, ["1001", "not uniform"])
    cases["missing column"] = ([",".join(x.split(",")[:-1]) for x in lines], ["zddot", "missing"])
    cases["too short for the order"] = (lines[:12001], ["too short for order 4"])
    for name, (text, words) in cases.items():
        path = os.path.join(tmp, name.replace(" ", "_") + ".csv")
        open(path, "w").write("\n".join(text) + "\n")
        extra = ["--period", "10", "--order", "4"] if name.startswith("too short") else []
        p = run(codesign, "identify", path, "--out", os.path.join(tmp, "bad"), *extra, ok=False)
        err = p.stderr.strip().splitlines()
        ok = p.returncode == 2 and len(err) == 1 and os.path.basename(path) in err[0] and all(w in err[0] for w in words)
        check(f"bad data ({name}): one error line naming the file and the problem", ok, err[0] if err else "(no message)")
    # a header without units: refused naming the column and both fixes; --units supplies them
    bare = [lines[0].replace(" [mm/s^2]", "", 1)] + lines[1:]
    path = os.path.join(tmp, "no_unit.csv")
    open(path, "w").write("\n".join(bare) + "\n")
    p = run(codesign, "identify", path, "--order", 4, "--out", os.path.join(tmp, "bad"), ok=False)
    err = p.stderr.strip().splitlines()
    check("a header without a unit: one error naming the file, the column and the fixes (`zddot [unit]`, --units)",
          p.returncode == 2 and len(err) == 1 and "no_unit.csv" in err[0] and "column 'zddot' has no unit" in err[0] and "--units zddot=UNIT" in err[0], err[0] if err else "(no message)")
    out_dir = os.path.join(tmp, "units")
    p = run(codesign, "identify", path, "--order", 4, "--units", "zddot=mm/s^2", "--out", out_dir)
    plant = json.load(open(os.path.join(out_dir, "plant.json")))
    plant = plant.get("plant", plant)
    check("--units zddot=mm/s^2 gives the plant file its unit (no empty unit in it)",
          plant["output_units"] == ["mm", "mm/s^2"] and all(plant["input_units"]), f"{plant['input_units']} {plant['output_units']}")
    p = run(codesign, "identify", exp, "--order", 4, "--units", "zddot=m/s2", "--out", os.path.join(tmp, "bad"), ok=False)
    err = p.stderr.strip().splitlines()
    check("--units that contradicts the header is refused naming both", p.returncode == 2 and err and "zddot [mm/s^2]" in err[-1] and "zddot=m/s2" in err[-1], err[-1] if err else "")


def main():
    codesign, fmu_dir, pyfmu = sys.argv[1], os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])
    with tempfile.TemporaryDirectory() as tmp:
        exp, ident = round_trip(codesign, fmu_dir, tmp)
        cross_check(codesign, fmu_dir, tmp, ident)
        nfoursid_report(exp)
        cubic_spring(codesign, pyfmu, tmp)
        bad_files(codesign, exp, tmp)
    finish()


if __name__ == "__main__":
    main()
