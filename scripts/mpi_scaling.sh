#!/usr/bin/env bash
# Designs/s of the sweep over MPI with 1, 2 and 3 evaluating ranks of one thread each (mpirun
# -n 2, 3, 4: rank 0 runs the GA beside them and takes next to no CPU), on a deliberately slow
# plant: the pythonfmu plant (seconds per evaluation, Python's lock held, so threads in one
# process could not do this). The runs alternate, ROUNDS times, so that this machine's speed
# changes fall on all of them; each line is one run, the last lines the medians and ratios.
# Also checks that every run wrote the same pareto.csv.
#
# POPULATION sets the GA's (default 40: generations of 1, 20 and 15 new designs, so 2 ranks
# can reach 36 / 19 = 1.89x at most; 80 makes the generations about twice as long).
#
# Usage: bash scripts/mpi_scaling.sh CODESIGN PLANT.fmu OUT_DIR [ROUNDS] [POPULATION]
set -euo pipefail
B=$1 PLANT=$2 OUT=$3 ROUNDS=${4:-2} POPULATION=${5:-40}
MPIRUN=(mpirun --oversubscribe)
[ "$(id -u)" -eq 0 ] && MPIRUN+=(--allow-run-as-root)
F=(--method ga --hybrid 0 --caps 2 --population "$POPULATION" --elite 1 --stall 1 --max-generations 2 --seed 3 --plant "$PLANT" --no-verify --threads 1 --quiet)
mkdir -p "$OUT"
: >"$OUT/rates.txt"
for round in $(seq "$ROUNDS"); do
  for ranks in 1 2 3; do
    out="$OUT/r${ranks}_$round"
    rm -rf "$out"
    "${MPIRUN[@]}" -n $((ranks + 1)) "$B" pareto "${F[@]}" --out "$out" >"$out.log" 2>&1
    line=$(grep '^pareto:' "$out.log")
    n=$(sed 's/.* s, \([0-9]*\) designs evaluated.*/\1/' <<<"$line")
    s=$(sed 's/pareto: [0-9]* caps in \([0-9.]*\) s.*/\1/' <<<"$line")
    echo "$ranks $n $s" | tee -a "$OUT/rates.txt"
    cmp "$out/pareto.csv" "$OUT/r1_1/pareto.csv"
  done
done
python3 - "$OUT/rates.txt" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
rate = {r: statistics.median(int(n) / float(s) for rr, n, s in rows if rr == r) for r in ("1", "2", "3")}
for r, v in rate.items():
    print(f"{r} evaluating rank(s): {v:.3f} designs/s (median of {sum(1 for x in rows if x[0] == r)}), {v / rate['1']:.2f}x one rank")
PY
