#!/usr/bin/env bash
# The main job: the paper's cost/performance Pareto sweep on the default plant, on a fresh
# machine (installs what is missing first). Arguments go to `codesign pareto`.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/setup.sh
cargo run --release --quiet -- pareto "$@"
