"""The sweep over MPI (issue #16), with Open MPI's mpirun and a codesign built with --features mpi.

1. Determinism: for seed 1 and a small GA, `mpirun -n 3 codesign pareto` (rank 0 runs the GA,
   ranks 1 and 2 evaluate) writes pareto.csv and pareto.json byte-identical to one process's,
   on the native path and on the FMU path (each rank with its own FMU instances); with
   --nsga2 its nsga2.csv too; `codesign validate` over MPI gives one process's validate.csv.
   The run over MPI writes mpi_batches.csv (every design answered once) and mpi_maps.csv.
2. Faults: a worker rank killed (SIGKILL) mid-sweep ends the job with a non-zero exit and a
   message naming --resume; `--resume` in one process, and again under mpirun after a second
   kill, gives the uninterrupted run's table.
3. Misuse: a command that does not run over MPI refuses once, naming itself.

Usage: python python/mpi_checks.py CODESIGN FMU_DIR
Exits non-zero on any failure; the last line is 'N passed, N failed'.
"""

import csv
import filecmp
import os
import signal
import subprocess
import sys
import tempfile
import time

from checks import check, finish

MPIRUN = ["mpirun", "--oversubscribe", "-n", "3"]
if os.geteuid() == 0:
    MPIRUN.insert(1, "--allow-run-as-root")





def run(cmd, timeout=900):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if p.returncode:
        print(" ".join(cmd), "->", p.returncode, p.stdout[-1500:], p.stderr[-1500:])
    return p


def small(generations, population=30, caps=3):
    g = ["--method", "ga", "--hybrid", "0", "--caps", str(caps), "--population", str(population), "--elite", "3", "--max-generations", str(generations)]
    return g + ["--seed", "1", "--no-verify", "--quiet", "--threads", "1"]


def same(a, b, names):
    diff = [n for n in names if not filecmp.cmp(os.path.join(a, n), os.path.join(b, n), shallow=False)]
    return not diff, "identical" if not diff else f"differ: {', '.join(diff)}"


def rank_pid(out, rank):
    """The pid of `codesign pareto --out OUT` on MPI rank `rank`, from /proc."""
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            cmd = open(f"/proc/{pid}/cmdline", "rb").read().split(b"\0")
            env = open(f"/proc/{pid}/environ", "rb").read().split(b"\0")
        except OSError:
            continue
        if b"pareto" in cmd and out.encode() in cmd and f"OMPI_COMM_WORLD_RANK={rank}".encode() in env:
            return int(pid)
    return None


def killed_run(codesign, flags, out):
    """Starts the sweep over MPI, kills rank 1 after the first checkpoint; (exit code, stderr)."""
    p = subprocess.Popen(MPIRUN + [codesign, "pareto"] + flags + ["--out", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    cp = os.path.join(out, "checkpoint.json")
    t0 = time.time()
    while not os.path.exists(cp) and p.poll() is None and time.time() - t0 < 300:
        time.sleep(0.1)
    pid = rank_pid(out, 1)
    if pid:
        os.kill(pid, signal.SIGKILL)
    _, err = p.communicate(timeout=300)
    return p.returncode, err, pid


def determinism(codesign, fmu_dir, tmp):
    arch = ["--seed", "1", "--no-verify", "--quiet", "--threads", "1"]
    for name, flags in [
        ("the default method (per architecture), native", arch + ["--exact"]),
        ("the GA, native", small(6)),
        ("the GA, FMU path (FMI 2.0, in process)", small(6) + ["--fmu", "--fmu-dir", fmu_dir]),
    ]:
        one, three = os.path.join(tmp, "one"), os.path.join(tmp, "three")
        a = run([codesign, "pareto"] + flags + ["--out", one])
        b = run(MPIRUN + [codesign, "pareto"] + flags + ["--out", three])
        ok = a.returncode == 0 and b.returncode == 0
        files = ["pareto.csv", "pareto.json"] + (["architectures.csv", "exact.csv"] if "--exact" in flags else [])
        check(f"{name}: mpirun -n 3 gives one process's {', '.join(files)}", ok and same(one, three, files)[0],
              same(one, three, files)[1] if ok else "a run failed")
        if ok:
            rows = list(csv.DictReader(open(os.path.join(three, "mpi_batches.csv"))))
            designs = sum(int(r["designs"]) for r in rows)
            ranks = sorted({r["rank"] for r in rows})
            maps = list(csv.DictReader(open(os.path.join(three, "mpi_maps.csv"))))
            check(f"{name}: mpi_batches.csv answers every design once, from both evaluating ranks",
                  designs == sum(int(m["designs"]) for m in maps) and ranks == ["1", "2"], f"{designs} designs in {len(rows)} batches from ranks {ranks}")
            check(f"{name}: the summary names the MPI backend", "2 MPI ranks evaluating" in b.stdout, b.stdout.strip().splitlines()[-1])
        run(["rm", "-rf", one, three])
    n1, n3 = os.path.join(tmp, "n1"), os.path.join(tmp, "n3")
    flags = small(3) + ["--nsga2", "--nsga2-generations", "3"]
    a, b = run([codesign, "pareto"] + flags + ["--out", n1]), run(MPIRUN + [codesign, "pareto"] + flags + ["--out", n3])
    ok = a.returncode == 0 and b.returncode == 0 and same(n1, n3, ["nsga2.csv", "pareto.json"])[0]
    check("--nsga2 over MPI: nsga2.csv identical to one process's", ok)
    v1, v3 = os.path.join(tmp, "v1"), os.path.join(tmp, "v3")
    plant = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "examples", "plant_4state.json")
    va = run([codesign, "validate", "--front", os.path.join(n1, "pareto.json"), "--plant-file", plant, "--out", v1])
    vb = run(MPIRUN + [codesign, "validate", "--front", os.path.join(n1, "pareto.json"), "--plant-file", plant, "--out", v3, "--threads", "1"])
    check("validate over MPI: validate.csv identical to one process's",
          va.returncode == 0 and vb.returncode == 0 and same(v1, v3, ["validate.csv"])[0])


def faults(codesign, fmu_dir, tmp):
    flags = small(25, population=40) + ["--fmu", "--fmu-dir", fmu_dir]
    ref = os.path.join(tmp, "ref")
    r = run([codesign, "pareto"] + flags + ["--out", ref])
    check("the uninterrupted reference sweep (one process)", r.returncode == 0)
    for how, resume in [("in one process", []), ("under mpirun -n 3", MPIRUN)]:
        out = os.path.join(tmp, "killed_" + how.split()[-1])
        rc, err, pid = killed_run(codesign, flags, out)
        check(f"killing rank 1 (pid {pid}) mid-sweep ends the job non-zero with a message naming --resume",
              pid is not None and rc != 0 and "--resume" in err and "rank 1" in err, f"exit {rc}; " + " | ".join(l for l in err.splitlines() if "rank" in l)[:400])
        started = time.time()
        r = run(resume + [codesign, "pareto"] + flags + ["--out", out, "--resume"])
        ok = r.returncode == 0 and same(ref, out, ["pareto.csv", "pareto.json"])[0]
        check(f"--resume {how} gives the uninterrupted table", ok, f"{time.time() - started:.1f} s")


def misuse(codesign):
    r = run(MPIRUN + [codesign, "road", "--out", "/nonexistent"])
    lines = [l for l in r.stderr.splitlines() if "over MPI only" in l]
    check("a command that does not run over MPI refuses once, naming itself", r.returncode != 0 and len(lines) == 1 and "`road`" in lines[0],
          lines[0] if lines else r.stderr[-300:])


def main():
    codesign, fmu_dir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    with tempfile.TemporaryDirectory() as tmp:
        determinism(codesign, fmu_dir, tmp)
        faults(codesign, fmu_dir, tmp)
        misuse(codesign)
    finish()


if __name__ == "__main__":
    main()
