#!/usr/bin/env bash
# The identification's speed (issue #15: at most 30 s for 60 s of 1 kHz data, 4 inputs and
# 2 outputs): records the default experiment through our plant FMU with 40 dB of noise, then
# times `codesign identify` three times per order and prints the median. Not a test: these
# machines are shared, so a figure is read, not asserted.
# Usage: scripts/bench_identify.sh [ORDERS...]   (default: 4 8)
set -euo pipefail
cd "$(dirname "$0")/.."
C=./target/release/codesign
[ -x "$C" ] || cargo build --release
[ -f target/fmu/fmi2/SuspensionPlant.fmu ] || "$C" fmu build --out target/fmu --lib-dir target/release
DIR=target/bench_identify
mkdir -p "$DIR"
"$C" excite --plant target/fmu/fmi2/SuspensionPlant.fmu --snr-db 40 --out "$DIR/exp.csv" | head -1
for order in "${@:-4 8}"; do
  for order_ in $order; do
    times=()
    for _ in 1 2 3; do
      t0=$(date +%s.%N)
      "$C" identify "$DIR/exp.csv" --order "$order_" --out "$DIR/out$order_" --quiet >/dev/null
      t1=$(date +%s.%N)
      times+=("$(python3 -c "print($t1 - $t0)")")
    done
    python3 -c "import statistics, sys; t = sorted(map(float, sys.argv[2:])); print(f'identify, 60 s of 1 kHz data, 4 inputs, 2 outputs, order {sys.argv[1]}: median {statistics.median(t):.2f} s (runs {\", \".join(f\"{x:.2f}\" for x in t)})')" "$order_" "${times[@]}"
  done
done
