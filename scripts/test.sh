#!/usr/bin/env bash
# The project's one test command (README, .ci/run). Works on a fresh Debian machine with a
# Rust toolchain and Python 3: installs what is missing (libclang-dev for the fmi crate's
# bindgen, a Python venv with FMPy), then runs every check below and counts them. Every step
# runs even when an earlier one failed; the closing line is "tests: N passed, N failed" and
# the exit code is non-zero when anything failed.
set -uo pipefail
cd "$(dirname "$0")/.."

. scripts/setup.sh
need_venv
need_mpi
need_chromium
# every cargo step builds with MPI, so the tests and the checks below share one binary
MPI=(--features suspension-codesign/mpi)

PASSED=0
FAILED=0
FAILURES=()
LOG=$(mktemp)

# run NAME COMMAND...: shows the step's output and adds its checks to the tally
run() {
  local name=$1
  shift
  step "$name"
  "$@" 2>&1 | tee "$LOG"
  local rc=${PIPESTATUS[0]}
  local counts
  counts=$(python3 scripts/tally.py "$LOG" "$rc")
  PASSED=$((PASSED + ${counts% *}))
  FAILED=$((FAILED + ${counts#* }))
  if [ "$rc" -ne 0 ]; then
    FAILURES+=("$name")
    echo "FAILED: $name (exit $rc)" >&2
  fi
}

run "format (cargo fmt --check)" cargo fmt --all --check
# one workspace build: features unify, so the tests below reuse every compiled crate
run "build the workspace (release, with MPI)" cargo build --release --workspace "${MPI[@]}"
run "build the FMUs" ./target/release/codesign fmu build --out target/fmu --lib-dir target/release
run "lints (clippy -D warnings), with MPI" cargo clippy --release --workspace --all-targets "${MPI[@]}" -- -D warnings
run "lints (clippy -D warnings), without MPI (the README's build)" cargo clippy --release --workspace --all-targets -- -D warnings
run "no function over 80 lines" python3 scripts/check_fn_length.py 80
run "Rust tests" cargo test --release --workspace "${MPI[@]}"
run "FMPy cross-checks" "$VENV/bin/python" python/fmpy_checks.py target/fmu
run "the closed loop in FMPy, in the master's step order, against codesign simulate" \
  "$VENV/bin/python" python/fmpy_closed_loop.py target/fmu target/release/codesign
run "every Reference FMU through codesign run (CS and ME, FMI 2.0 and 3.0) against FMPy" \
  "$VENV/bin/python" python/reference_fmus.py target/release/codesign
run "the hostile-input corpus (crafted archives, files, CLI misuse, FMI calls in wrong states)" \
  "$VENV/bin/python" python/hostile_corpus.py target/release/codesign target/fmu
crosscheck() {
  rm -rf target/crosscheck
  ./target/release/codesign crosscheck export target/crosscheck --fmu-dir target/fmu >/dev/null &&
    "$VENV/bin/python" python/crosscheck_validate.py target/crosscheck
}
run "FMI Cross-Check files, validated by FMPy" crosscheck

# FV within `tol` of `want`, read from the command's last line
check_fv() {
  local want=$1 tol=$2
  shift 2
  local line
  line=$("$@" | tail -n 1)
  echo "$* -> $line"
  python3 -c "import sys; fv = float('$line'.split()[2]); sys.exit(0 if abs(fv - $want) <= $tol else 1)" ||
    { echo "FAIL: expected FV = $want +- $tol" >&2; return 1; }
}
pyfmu() {
  mkdir -p target/pyfmu &&
    "$VENV/bin/pythonfmu" build -f python/nonlinear_plant.py models/data/surrogate_plant.json -d target/pyfmu >/dev/null &&
    check_fv 85526 1 ./target/release/codesign simulate --plant target/pyfmu/NonlinearPlant.fmu --out target/out/pyfmu
}
run "plant swap: a pythonfmu plant through codesign simulate" pyfmu
run "identification: excite, identify, fmu build --plant, against the true plant, numpy and nfoursid" \
  "$VENV/bin/python" python/identify_checks.py target/release/codesign target/fmu target/pyfmu/NonlinearPlant.fmu
isolation() {
  "$VENV/bin/pythonfmu" build -f python/crash_plant.py -d target/pyfmu >/dev/null &&
    "$VENV/bin/python" python/isolation_checks.py target/release/codesign target/pyfmu/CrashPlant.fmu
}
run "process isolation: sweeps over a plant FMU that segfaults, aborts or hangs on some designs" isolation
run "your rig: a sweep on a pythonfmu plant FMU, on a plant file, on a catalogue of one's own; validate" \
  "$VENV/bin/python" python/rig_checks.py target/release/codesign target/pyfmu/NonlinearPlant.fmu
run "other tools' plants: other names with --map alone, an FMU that refuses fmi2Reset (pythonfmu)" \
  "$VENV/bin/python" python/interop_checks.py target/release/codesign target/fmu
run "the sweep over MPI (mpirun -n 3): the same tables as one process, a killed rank and --resume" \
  "$VENV/bin/python" python/mpi_checks.py target/release/codesign target/fmu
fourstate() {
  ./target/release/codesign fmu build --plant examples/plant_4state.json --out target/fmu4 --lib-dir target/release >/dev/null || return 1
  local native4
  native4=$(./target/release/codesign simulate --native --plant-file examples/plant_4state.json --out target/out/native4 | tail -n 1 | cut -d' ' -f3)
  check_fv "$native4" 1e-3 ./target/release/codesign simulate --plant target/fmu4/fmi3/SuspensionPlant.fmu --out target/out/fmu4
}
run "plant swap: the 4-state plant FMU against the native loop on its plant file" fourstate

bode_lti() {
  ./target/release/codesign bode --out target/out/bode | tee target/out/bode.txt | tail -n 1
  python3 -c "import re,sys; l=open('target/out/bode.txt').read().splitlines()[-1]; db,deg=map(float,re.findall(r'max (\S+) dB, (\S+) deg',l)[0]); sys.exit(0 if db<0.1 and deg<1 else 1)" ||
    { echo "FAIL: simulated and analytic responses differ by more than 0.1 dB / 1 deg" >&2; return 1; }
}
run "frequency response (codesign bode) of our plant FMU against the analytic one" bode_lti
bode_py() {
  ./target/release/codesign bode --plant target/pyfmu/NonlinearPlant.fmu --out target/out/bode_py >target/out/bode_py.txt || return 1
  kp() { grep "P  PM 60" "$1" | sed 's/.*kp = \([0-9.]*\).*/\1/'; }
  python3 -c "import sys; a,b=$(kp target/out/bode.txt),$(kp target/out/bode_py.txt); print('P PM 60 gain: LTI FMU', a, 'pythonfmu plant', b); sys.exit(0 if abs(a-b)<=0.01*a else 1)" ||
    { echo "FAIL: the pythonfmu plant's tuned gain differs from the LTI plant's by more than 1 %" >&2; return 1; }
}
run "frequency response of the pythonfmu plant: the same tuned gain" bode_py

compare() {
  # a fresh sweep: an older binary's out/pareto must not pass for this one's
  rm -rf out/pareto
  ./target/release/codesign compare | tail -n 1 || return 1
  # the default sweep (seed 1) must keep its table: costs exact, FV within 1e-9
  python3 scripts/check_front.py tests/data/pareto_seed1.csv out/pareto/pareto.csv || return 1
  for f in compare.csv compare.md compare.svg; do
    test -s "out/pareto/compare/$f" || { echo "FAIL: out/pareto/compare/$f missing" >&2; return 1; }
  done
}
run "front quality: the default method within 0.5 % of the exact front at every cap with at most 3,000 evaluations, the GA within 1 %, seeds 1-5 (target/front_quality/)" \
  "$VENV/bin/python" scripts/front_quality.py target/release/codesign --out target/front_quality --runs arch,ga --check

run "baselines against the co-design front (codesign compare; runs the default sweep when out/pareto has no front)" compare

report() {
  ./target/release/codesign road --out target/out/road >/dev/null &&
    ./target/release/codesign validate --front out/pareto/pareto.json --plant-file examples/plant_4state.json >/dev/null &&
    ./target/release/codesign report --sweep out/pareto --bode target/out/bode &&
    mkdir -p target/ci-artifacts &&
    "$VENV/bin/python" python/report_check.py target/release/codesign out/pareto/report/index.html target/ci-artifacts/report.png \
      out/pareto target/out
}
run "what a person looks at: every SVG's ticks read back, the report in headless Chromium (screenshot: target/ci-artifacts/report.png)" report

rm -f "$LOG"
if [ ${#FAILURES[@]} -gt 0 ]; then
  printf '\nfailed steps:\n' >&2
  printf '  %s\n' "${FAILURES[@]}" >&2
fi
echo "tests: $PASSED passed, $FAILED failed"
[ "$FAILED" -eq 0 ] && [ ${#FAILURES[@]} -eq 0 ]
