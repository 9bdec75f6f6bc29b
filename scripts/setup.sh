# Sourced by scripts/test.sh and scripts/pareto.sh: installs what a fresh Debian machine with a
# Rust toolchain and Python 3 lacks. VENV is set to the Python venv it prepares.

step() { printf '\n== %s\n' "$*" >&2; }

if ! ls /usr/lib/llvm-*/lib/libclang.so* >/dev/null 2>&1 && ! ldconfig -p 2>/dev/null | grep -q 'libclang[-.0-9]*\.so'; then
  step "installing libclang-dev (needed by the fmi crate's bindgen)"
  if [ "$(id -u)" -eq 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libclang-dev >/dev/null
  else
    echo "libclang is missing: run 'sudo apt-get install libclang-dev' and try again" >&2
    exit 1
  fi
fi

# need_mpi: Open MPI for `--features mpi` and the MPI checks (Debian's openmpi-bin, libopenmpi-dev)
need_mpi() {
  if ! command -v mpirun >/dev/null || ! command -v mpicc >/dev/null; then
    step "installing Open MPI (openmpi-bin, libopenmpi-dev) for the sweep over MPI"
    if [ "$(id -u)" -eq 0 ]; then
      apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq openmpi-bin libopenmpi-dev >/dev/null
    else
      echo "Open MPI is missing: run 'sudo apt-get install openmpi-bin libopenmpi-dev' and try again" >&2
      exit 1
    fi
  fi
}

# need_chromium: Debian's Chromium, to render the report as a person would see it
need_chromium() {
  if ! command -v chromium >/dev/null; then
    step "installing Chromium (headless, for the report check)"
    if [ "$(id -u)" -eq 0 ]; then
      apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
    else
      echo "Chromium is missing: run 'sudo apt-get install chromium' and try again" >&2
      exit 1
    fi
  fi
}

for tool in rustfmt cargo-clippy; do
  command -v "$tool" >/dev/null || { echo "$tool is missing: run 'rustup component add rustfmt clippy' and try again" >&2; exit 1; }
done

VENV=${CODESIGN_VENV:-.venv}
need_venv() {
  # casadi: another exporter (FMI 3.0 Model Exchange), pinned: its FMU export is new
  if ! "$VENV/bin/python" -c "import fmpy, scipy, numpy, pythonfmu, libcosimpy, nfoursid, matplotlib, casadi; assert casadi.__version__ == '3.8.2'" >/dev/null 2>&1; then
    step "creating the Python venv $VENV with fmpy, scipy, numpy, pythonfmu, libcosimpy, nfoursid, matplotlib, casadi"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install -q --disable-pip-version-check fmpy scipy numpy pythonfmu libcosimpy nfoursid matplotlib casadi==3.8.2
  fi
}
