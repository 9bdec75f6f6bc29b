#!/usr/bin/env bash
# The project's one test command (README, .ci/run). Works on a fresh Debian machine with a
# Rust toolchain and Python 3: installs what is missing (libclang-dev for the fmi crate's
# bindgen, a Python venv with FMPy), builds the FMUs, runs the Rust tests and the FMPy checks.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n== %s\n' "$*"; }

if ! ls /usr/lib/llvm-*/lib/libclang.so* >/dev/null 2>&1 && ! ldconfig -p 2>/dev/null | grep -q 'libclang[-.0-9]*\.so'; then
  step "installing libclang-dev (needed by the fmi crate's bindgen)"
  if [ "$(id -u)" -eq 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libclang-dev >/dev/null
  else
    echo "libclang is missing: run 'sudo apt-get install libclang-dev' and try again" >&2
    exit 1
  fi
fi

VENV=${CODESIGN_VENV:-.venv}
if ! "$VENV/bin/python" -c "import fmpy, scipy, numpy" >/dev/null 2>&1; then
  step "creating the Python venv $VENV with fmpy, scipy, numpy"
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q --disable-pip-version-check fmpy scipy numpy
fi

step "building the workspace and the FMUs (release)"
# one workspace build: features unify, so the tests below reuse every compiled crate
cargo build --release --workspace
./target/release/codesign fmu build --out target/fmu --lib-dir target/release

step "Rust tests"
cargo test --release --workspace

step "FMPy cross-checks"
"$VENV/bin/python" python/fmpy_checks.py target/fmu
