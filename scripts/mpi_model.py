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

`--replay` adds the dispatch as the code runs it (`evaluate/ranks.rs` `try_map`), played over
the same maps: batches of one design (one thread per rank) go round the ranks, each idle rank
its first before any its second, at most DEPTH = 2 held per rank, the next sent to the rank
that answers; each design's compute time drawn in turn from the costs file's per-batch times
(so uneven designs leave ranks idle at the end of a map as they do in a run), rank 0's h per
batch served one at a time.

Usage: python scripts/mpi_model.py --workload MAPS.csv --costs BATCHES.csv [--latency-us L]
       [--compute-s C] [--ranks 1,2,3,16,64,256] [--replay]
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


DEPTH = 2


def replay_map(times, r, latency, h, fill=False):
    """One map of designs with compute `times` on `r` ranks, as try_map dispatches it: the
    map's wall time. `fill`: the dispatch before stop 19, each rank filled to DEPTH before
    the next got any."""
    import heapq
    n = len(times)
    nxt, clock = 0, 0.0
    busy_until = [0.0] * r  # when each rank's queued work ends
    held = [0] * r
    answers = []  # (time an answer reaches rank 0, rank)
    done = 0

    def send(i, now):
        nonlocal nxt
        start = max(busy_until[i], now + latency / 2)
        busy_until[i] = start + times[nxt]
        heapq.heappush(answers, (busy_until[i] + latency / 2, i))
        held[i] += 1
        nxt += 1

    while done < n:
        for depth in range(DEPTH):
            for i in range(r):
                while (held[i] < DEPTH if fill else held[i] == depth) and nxt < n:
                    clock += h
                    send(i, clock)
                    if not fill:
                        break
        t, i = heapq.heappop(answers)
        clock = max(clock, t) + h
        held[i] -= 1
        done += 1
    return clock


def replay(maps, per_design, latency, h, ranks, fill=False):
    out = []
    for r in ranks:
        k, total = 0, 0.0
        for n in maps:
            times = [per_design[(k + j) % len(per_design)] for j in range(n)]
            k += n
            total += replay_map(times, r, latency, h, fill)
        out.append((r, total))
    t1 = out[0][1] if ranks[0] == 1 else None
    return [(r, t, (t1 / t) if t1 else float("nan")) for r, t in out]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workload", required=True, help="mpi_maps.csv of the sweep to model (designs per generation or round)")
    ap.add_argument("--costs", required=True, help="mpi_batches.csv of a run on the plant to model (compute and handling times)")
    ap.add_argument("--latency-us", type=float, default=0.0, help="round trip of a one-design message [us] (the run's summary line)")
    ap.add_argument("--compute-s", type=float, help="compute time per design [s] instead of the costs file's mean")
    ap.add_argument("--ranks", default="1,2,3,16,64,256")
    ap.add_argument("--replay", action="store_true", help="also replay the code's own dispatch over the maps (slower)")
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
    ranks = [int(x) for x in a.ranks.split(",")]
    print(f"{'ranks':>6} {'time':>12} {'speed-up':>9} {'efficiency':>10}")
    for r, t, s in model(maps, c, latency, h, ranks):
        print(f"{r:>6} {t:>10.0f} s {s:>8.1f}x {100 * s / r:>9.0f} %")
    if a.replay:
        if a.compute_s is not None:
            per_design = [a.compute_s]
        else:
            per_design = [float(b["compute_s"]) / int(b["designs"]) for b in batches if int(b["designs"]) > 0]
            # the costs file's designs in their own proportion to the mean the model uses
            mean = sum(per_design) / len(per_design)
            per_design = [x * c / mean for x in per_design]
        ranks = ranks if ranks[0] == 1 else [1] + ranks
        for fill, label in ((False, "the code's dispatch (round robin, DEPTH 2)"), (True, "the dispatch before stop 19 (each rank filled to DEPTH first)")):
            print(f"replay of {label}, each design its own time:")
            print(f"{'ranks':>6} {'time':>12} {'speed-up':>9} {'efficiency':>10}")
            for r, t, s in replay(maps, per_design, latency, h, ranks, fill):
                print(f"{r:>6} {t:>10.0f} s {s:>8.1f}x {100 * s / r:>9.0f} %")


if __name__ == "__main__":
    main()
