"""The default sweep's table against the one kept in tests/data: the same points, caps, costs
and designs' hardware exactly, FV within 1e-9 relative (a sweep is deterministic for a seed;
the tolerance leaves room for another libm). A changed table is a finding: update the kept
one only with a note saying why.

Usage: python3 scripts/check_front.py KEPT.csv NEW.csv   (last line "N passed, N failed")
"""

import csv
import sys


def rows(path):
    return list(csv.DictReader(open(path)))


def main():
    kept, new = rows(sys.argv[1]), rows(sys.argv[2])
    problems = []
    if len(kept) != len(new):
        problems.append(f"{len(new)} points, the kept table has {len(kept)}")
    for a, b in zip(kept, new):
        for k in ("point", "cap_percent", "cost_percent", "i_act_f", "i_act_r", "b_sen_z", "b_sen_zdd", "b_cl_z", "b_cl_zdd"):
            if a[k] != b[k]:
                problems.append(f"point {a['point']}: {k} {b[k]} (kept: {a[k]})")
        fa, fb = float(a["fv_um_s2"]), float(b["fv_um_s2"])
        if abs(fa - fb) > 1e-9 * fa:
            problems.append(f"point {a['point']}: FV {fb} (kept: {fa})")
    for p in problems:
        print("FAIL", p)
    ok = not problems
    print(f"{'ok  ' if ok else 'FAIL'} the default sweep's table (seed 1) is the kept one: {len(new)} points")
    print(f"{int(ok)} passed, {int(not ok)} failed")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
