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
echo "swaps: 2 passed, 0 failed"
