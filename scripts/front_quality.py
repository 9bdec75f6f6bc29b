#!/usr/bin/env python3
"""Front-quality benchmark: how close each sweep method comes to the exact front, and at what
cost in evaluations and time, over several seeds.

    python3 scripts/front_quality.py target/release/codesign [--out DIR] [--seeds 1-5]
        [--runs arch,arch-30,arch-120,ga,ga-nohybrid,ga-small] [--threads N] [--check]

First the reference: `codesign pareto --exact` (every architecture with 10x the budget and 3
starts); where any run of the benchmark finds a better design at a cap than the reference
does, the reference takes it and the table says so. Then each run and seed: distinct
evaluations (run.json's "designs evaluated"), wall time, the worst and mean gap per cap to
the reference, and the hypervolume (against 100 % cost and the passive FV). Writes
DIR/front_quality.csv, DIR/front_quality.md and DIR/front_quality.svg (and .png: worst gap
against evaluations, log axes). With --check it exits 1 unless every `arch` run is within 0.5 % of
the reference at every cap with at most 3,000 evaluations, and every `ga` run within 1 %
(issue 24's acceptance).
"""

import argparse
import csv
import json
import os
import subprocess
import sys
import time

# name -> extra flags of `codesign pareto`
RUNS = {
    "arch": ["--method", "arch"],
    "arch-30": ["--method", "arch", "--budget", "30"],
    "arch-120": ["--method", "arch", "--budget", "120"],
    "ga": ["--method", "ga"],
    "ga-nohybrid": ["--method", "ga", "--hybrid", "0"],
    "ga-small": ["--method", "ga", "--population", "50", "--elite", "5", "--stall", "5"],
}
LIMITS = {"arch": (0.5, 3000), "ga": (1.0, None)}


def seeds_of(text):
    out = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out.extend(range(int(a), int(b or a) + 1))
    return out


def read_front(path):
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            rows.append((float(r["cap_percent"]), float(r["cost_percent"]), float(r["fv_um_s2"])))
    return rows


def best_within(points, cap):
    fvs = [fv for _, cost, fv in points if cost <= cap + 1e-9]
    return min(fvs) if fvs else None


def hypervolume(points, ref):
    """2-D hypervolume of (cost, FV) points against ref = (cost, FV), both minimised."""
    pts = sorted((c, f) for _, c, f in points if c < ref[0] and f < ref[1])
    hv, best = 0.0, ref[1]
    for i, (c, f) in enumerate(pts):
        best = min(best, f)
        nxt = pts[i + 1][0] if i + 1 < len(pts) else ref[0]
        hv += (nxt - c) * (ref[1] - best)
    return hv


def pareto(exe, out, seed, flags, threads, extra=()):
    cmd = [exe, "--quiet", "pareto", "--out", out, "--seed", str(seed), "--no-verify", "--threads", str(threads), *flags, *extra]
    t0 = time.monotonic()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seconds = time.monotonic() - t0
    if r.returncode != 0:
        sys.exit(f"front_quality: {' '.join(cmd)} failed (exit {r.returncode}): {r.stderr.strip()}")
    with open(os.path.join(out, "run.json")) as f:
        run = json.load(f)
    return seconds, run


LABELS = {
    "arch": "per architecture, budget 60 (default)",
    "arch-30": "per architecture, budget 30",
    "arch-120": "per architecture, budget 120",
    "ga": "GA, Table 4 settings (mended)",
    "ga-nohybrid": "GA, Table 4 settings, no hybrid step",
    "ga-small": "GA, population 50, stall 5",
}


def figure(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    fig, ax = plt.subplots(figsize=(8, 5), dpi=100)
    floor = 1e-4
    for name in dict.fromkeys(r["run"] for r in rows):
        xs = [r["evaluations"] for r in rows if r["run"] == name]
        ys = [max(r["worst_gap_percent"], floor) for r in rows if r["run"] == name]
        ax.scatter(xs, ys, label=LABELS.get(name, name), s=30, alpha=0.75)
    ax.set_xscale("log")
    ax.set_yscale("log")
    for level, style in ((0.5, "--"), (1.0, ":")):
        ax.axhline(level, color="grey", lw=0.8, ls=style)
        ax.annotate(f"{level:g} %", (1.0, level), xycoords=("axes fraction", "data"), xytext=(-4, 3), textcoords="offset points",
                    ha="right", color="grey", fontsize=8)
    plain = FuncFormatter(lambda v, _: f"{v:,.0f}" if v >= 1 else f"{v:g}")
    ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(plain)
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.set_xlabel("distinct evaluations per sweep (15 caps)")
    ax.set_ylabel("worst gap to the exact front over the caps [%]")
    ax.set_title(f"Front quality against cost, one marker per seed (a gap of 0 drawn at {floor:g} %)", fontsize=10)
    ax.grid(True, which="major", alpha=0.3)
    ax.grid(True, which="minor", alpha=0.1)
    ax.legend(fontsize=8, loc="upper center")
    fig.tight_layout()
    fig.savefig(path)
    fig.savefig(path[: -len(".svg")] + ".png")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("codesign")
    ap.add_argument("--out", default="target/front_quality")
    ap.add_argument("--seeds", default="1-5")
    ap.add_argument("--runs", default=",".join(RUNS))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    exe = os.path.abspath(a.codesign)
    os.makedirs(a.out, exist_ok=True)
    names = a.runs.split(",")
    for n in names:
        if n not in RUNS:
            sys.exit(f"front_quality: unknown run '{n}' (known: {', '.join(RUNS)})")
    seeds = seeds_of(a.seeds)

    ref_dir = os.path.join(a.out, "reference")
    ref_seconds, ref_run = pareto(exe, ref_dir, 1, ["--method", "arch"], a.threads, ["--exact"])
    exact = read_front(os.path.join(ref_dir, "exact.csv"))
    caps = [c for c, _, _ in read_front(os.path.join(ref_dir, "pareto.csv"))]
    ref = {cap: best_within(exact, cap) for cap in caps}
    passive = ref[0.0]
    print(f"reference: codesign pareto --exact in {ref_seconds:.1f} s, {ref_run['designs evaluated']} designs for its sweep")

    rows, fronts = [], {}
    for name in names:
        for seed in seeds:
            out = os.path.join(a.out, f"{name}_seed{seed}")
            seconds, run = pareto(exe, out, seed, RUNS[name], a.threads)
            pts = read_front(os.path.join(out, "pareto.csv"))
            fronts[(name, seed)] = pts
            rows.append({"run": name, "seed": seed, "evaluations": run["designs evaluated"], "seconds": round(seconds, 2), "sweep_seconds": run["sweep wall time [s]"]})
            print(f"{name} seed {seed}: {run['designs evaluated']} designs in {seconds:.1f} s", flush=True)

    improved = 0
    for pts in fronts.values():
        for cap in caps:
            b = best_within(pts, cap)
            if b is not None and b < ref[cap] * (1 - 1e-12):
                ref[cap] = b
                improved += 1
    for r in rows:
        pts = fronts[(r["run"], r["seed"])]
        gaps = [(best_within(pts, cap) - ref[cap]) / ref[cap] * 100.0 for cap in caps]
        worst = max(range(len(caps)), key=lambda k: gaps[k])
        r["worst_gap_percent"] = max(gaps[worst], 0.0)
        r["worst_cap_percent"] = round(caps[worst], 1)
        r["mean_gap_percent"] = sum(max(g, 0.0) for g in gaps) / len(gaps)
        r["hypervolume"] = hypervolume(pts, (100.0 + 1e-9, passive * 1.0000001))
    ref_hv = hypervolume(exact, (100.0 + 1e-9, passive * 1.0000001))

    keys = ["run", "seed", "evaluations", "seconds", "sweep_seconds", "worst_gap_percent", "worst_cap_percent", "mean_gap_percent", "hypervolume"]
    with open(os.path.join(a.out, "front_quality.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    md = [
        f"Reference: `codesign pareto --exact` (seed 1; {improved} cap value(s) improved by a benchmark run), hypervolume {ref_hv:.1f} % x um/s^2.",
        "",
        "| run | seed | distinct evaluations | wall time [s] | worst gap [%] (at cap) | mean gap [%] | hypervolume |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        md.append(
            f"| {r['run']} | {r['seed']} | {r['evaluations']:,} | {r['seconds']:.1f} | {r['worst_gap_percent']:.3f} ({r['worst_cap_percent']} %) | {r['mean_gap_percent']:.3f} | {r['hypervolume']:.1f} |"
        )
    md.append("")
    md.append("| run | seeds | evaluations (median) | worst gap over the seeds [%] | seeds within 0.5 % / 1 % |")
    md.append("|---|---|---|---|---|")
    for name in names:
        rs = [r for r in rows if r["run"] == name]
        ev = sorted(r["evaluations"] for r in rs)[len(rs) // 2]
        worst = max(r["worst_gap_percent"] for r in rs)
        w05 = sum(r["worst_gap_percent"] <= 0.5 for r in rs)
        w1 = sum(r["worst_gap_percent"] <= 1.0 for r in rs)
        md.append(f"| {name} | {len(rs)} | {ev:,} | {worst:.3f} | {w05} / {w1} |")
    text = "\n".join(md) + "\n"
    with open(os.path.join(a.out, "front_quality.md"), "w") as f:
        f.write(text)
    print(text)
    figure(rows, os.path.join(a.out, "front_quality.svg"))
    print(f"wrote {a.out}/front_quality.csv, front_quality.md, front_quality.svg, front_quality.png")

    if a.check:
        bad = []
        for r in rows:
            kind = "arch" if r["run"].startswith("arch") else "ga"
            if r["run"] not in ("arch", "ga"):
                continue
            gap, most = LIMITS[kind]
            if r["worst_gap_percent"] > gap:
                bad.append(f"{r['run']} seed {r['seed']}: worst gap {r['worst_gap_percent']:.3f} % at the {r['worst_cap_percent']} % cap (limit {gap} %)")
            if most is not None and r["evaluations"] > most:
                bad.append(f"{r['run']} seed {r['seed']}: {r['evaluations']} evaluations (limit {most})")
        checked = sum(1 for r in rows if r["run"] in ("arch", "ga"))
        failed = len({b.split(":")[0] for b in bad})
        for b in bad:
            print(f"FAIL: {b}")
        print(f"front-quality: {checked - failed} passed, {failed} failed")
        sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
