"""The sweep's expected speed-up over MPI ranks, from what a run measured (issue #16).

A sweep hands the evaluating ranks one batch of new designs at a time (a "map": the designs not
seen before of one GA generation, or of one round of the per-architecture method, which asks one
point of every architecture of the level being solved: 12, 24 or 9 at most with the paper's
catalogue) and waits for all of them before the next. With
R evaluating ranks of one thread each, a map of n designs takes ceil(n / R) evaluations in a row,
each costing the compute time c plus the message round trip L; and rank 0 handles every batch
itself (h per batch: encode, send, decode), which bounds a map at n h however many ranks there are:

    T(R) = sum over maps of max(ceil(n / R) (c + L), n h),   speed-up S(R) = T(1) / T(R)

The GA's own work between maps is left out (milliseconds a generation against seconds of
evaluations on a slow plant). The model's inputs are all measured: n per map from a run's
mpi_maps.csv (the workload: e.g. the paper's sweep), c, h and the bytes from mpi_batches.csv
(the costs: e.g. a run on a slow plant), L from the run's summary line (--latency-us).

Usage: python scripts/mpi_model.py --workload MAPS.csv --costs BATCHES.csv [--latency-us L]
       [--compute-s C] [--ranks 1,2,3,16,64,256]
"""

import argparse
import csv
import math


def load(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def model(maps, c, latency, h, ranks):
    t = lambda r: sum(max(math.ceil(n / r) * (c + latency), n * h) for n in maps)
    t1 = t(1)
    return [(r, t(r), t1 / t(r)) for r in ranks]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workload", required=True, help="mpi_maps.csv of the sweep to model (designs per generation or round)")
    ap.add_argument("--costs", required=True, help="mpi_batches.csv of a run on the plant to model (compute and handling times)")
    ap.add_argument("--latency-us", type=float, default=0.0, help="round trip of a one-design message [us] (the run's summary line)")
    ap.add_argument("--compute-s", type=float, help="compute time per design [s] instead of the costs file's mean")
    ap.add_argument("--ranks", default="1,2,3,16,64,256")
    a = ap.parse_args()
    maps = [int(r["designs"]) for r in load(a.workload)]
    batches = load(a.costs)
    designs = sum(int(b["designs"]) for b in batches)
    c = a.compute_s if a.compute_s is not None else sum(float(b["compute_s"]) for b in batches) / designs
    h = sum(float(b["handling_s"]) for b in batches) / len(batches)
    nbytes = sum(int(b["bytes_out"]) + int(b["bytes_in"]) for b in batches) / len(batches)
    latency = a.latency_us * 1e-6
    print(f"workload: {len(maps)} maps (GA generations or rounds), {sum(maps)} designs, {min(maps)}..{max(maps)} per map (median {sorted(maps)[len(maps) // 2]})")
    print(f"costs: c = {c:.4g} s per design, L = {latency * 1e6:.1f} us, h = {h * 1e6:.1f} us per batch on rank 0, {nbytes:.0f} bytes per batch")
    print(f"{'ranks':>6} {'time':>12} {'speed-up':>9} {'efficiency':>10}")
    for r, t, s in model(maps, c, latency, h, [int(x) for x in a.ranks.split(",")]):
        print(f"{r:>6} {t:>10.0f} s {s:>8.1f}x {100 * s / r:>9.0f} %")


if __name__ == "__main__":
    main()
