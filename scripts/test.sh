#!/usr/bin/env bash
# The project's one test command (README, .ci/run). Works on a fresh Debian machine with a
# Rust toolchain and Python 3: installs what is missing (libclang-dev for the fmi crate's
# bindgen, a Python venv with FMPy), builds the FMUs, runs the Rust tests and the FMPy checks.
set -euo pipefail
cd "$(dirname "$0")/.."

. scripts/setup.sh
need_venv

step "building the workspace and the FMUs (release)"
# one workspace build: features unify, so the tests below reuse every compiled crate
cargo build --release --workspace
./target/release/codesign fmu build --out target/fmu --lib-dir target/release

step "Rust tests"
cargo test --release --workspace

step "FMPy cross-checks"
"$VENV/bin/python" python/fmpy_checks.py target/fmu

step "the closed loop in FMPy, in the master's step order, against codesign simulate"
"$VENV/bin/python" python/fmpy_closed_loop.py target/fmu target/release/codesign

step "FMI Cross-Check files, validated by FMPy"
rm -rf target/crosscheck
./target/release/codesign crosscheck export target/crosscheck --fmu-dir target/fmu >/dev/null
"$VENV/bin/python" python/crosscheck_validate.py target/crosscheck

step "plant swap: a pythonfmu plant and the 4-state plant through codesign simulate"
# FV within 1 um/s^2 of the reference, read from the command's last line
check_fv() {
  local want=$1 tol=$2; shift 2
  local line; line=$("$@" | tail -n 1)
  echo "$* -> $line"
  python3 -c "import sys; fv = float('$line'.split()[2]); sys.exit(0 if abs(fv - $want) <= $tol else 1)" \
    || { echo "FAIL: expected FV = $want +- $tol" >&2; exit 1; }
}
mkdir -p target/pyfmu
"$VENV/bin/pythonfmu" build -f python/nonlinear_plant.py models/data/surrogate_plant.json -d target/pyfmu >/dev/null
check_fv 85526 1 ./target/release/codesign simulate --plant target/pyfmu/NonlinearPlant.fmu --out target/out/pyfmu
./target/release/codesign fmu build --plant examples/plant_4state.json --out target/fmu4 --lib-dir target/release >/dev/null
native4=$(./target/release/codesign simulate --native --plant-file examples/plant_4state.json --out target/out/native4 | tail -n 1 | cut -d' ' -f3)
check_fv "$native4" 1e-3 ./target/release/codesign simulate --plant target/fmu4/fmi3/SuspensionPlant.fmu --out target/out/fmu4

step "frequency response (codesign bode) of our plant FMU and of the pythonfmu plant"
./target/release/codesign bode --out target/out/bode | tee target/out/bode.txt | tail -n 1
python3 -c "import re,sys; l=open('target/out/bode.txt').read().splitlines()[-1]; db,deg=map(float,re.findall(r'max (\S+) dB, (\S+) deg',l)[0]); sys.exit(0 if db<0.1 and deg<1 else 1)" \
  || { echo "FAIL: simulated and analytic responses differ by more than 0.1 dB / 1 deg" >&2; exit 1; }
./target/release/codesign bode --plant target/pyfmu/NonlinearPlant.fmu --out target/out/bode_py > target/out/bode_py.txt
kp() { grep "P  PM 60" "$1" | sed 's/.*kp = \([0-9.]*\).*/\1/'; }
python3 -c "import sys; a,b=$(kp target/out/bode.txt),$(kp target/out/bode_py.txt); print('P PM 60 gain: LTI FMU', a, 'pythonfmu plant', b); sys.exit(0 if abs(a-b)<=0.01*a else 1)" \
  || { echo "FAIL: the pythonfmu plant's tuned gain differs from the LTI plant's by more than 1 %" >&2; exit 1; }

step "baselines against the co-design front (codesign compare; runs the default sweep when out/pareto has no front)"
./target/release/codesign compare | tail -n 1
for f in compare.csv compare.md compare.svg; do test -s "out/compare/$f" || { echo "FAIL: out/compare/$f missing" >&2; exit 1; }; done
echo "swaps: 2 passed, 0 failed"
