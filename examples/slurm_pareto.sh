#!/usr/bin/env bash
# The paper's sweep over MPI on a Slurm cluster: rank 0 runs the GA and writes every output,
# the other ranks evaluate. A plant FMU from another tool is the case that needs a cluster:
# each evaluating rank runs its own instances (in worker processes, so a crashing FMU costs one
# design). Build first on a login node: cargo build --release --features mpi
#
#   sbatch examples/slurm_pareto.sh path/to/Plant.fmu
#
# One thread per rank: Slurm places the ranks, and dynamic batches keep them busy. The speed-up
# is bounded by the designs a GA generation adds (scripts/mpi_model.py, README "Over MPI").
#SBATCH --job-name=codesign-pareto
#SBATCH --ntasks=65
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --output=codesign-pareto-%j.log
set -euo pipefail
PLANT=${1:?usage: sbatch examples/slurm_pareto.sh PLANT.fmu}
OUT=${OUT:-out/pareto-$SLURM_JOB_ID}
# Open MPI's mpirun reads the allocation from Slurm and starts every rank with the same command
# line. (With `srun`, codesign must see its rank before MPI starts: it reads Open MPI's
# OMPI_COMM_WORLD_* or PMI_RANK/PMI_SIZE, so use `srun --mpi=pmi2`.)
mpirun -n "$SLURM_NTASKS" ./target/release/codesign pareto --plant "$PLANT" --threads 1 --out "$OUT" "${@:2}"
# A job that hit its time limit or lost a node continues from its last checkpoint:
#   OUT=out/pareto-<old job id> sbatch examples/slurm_pareto.sh PLANT.fmu --resume
