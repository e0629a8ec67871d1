#!/usr/bin/python3
"""Runs on several MPI ranks against the same run in one process (tests/CMakeLists.txt, mpi.*).

  mpi_ranks.py identity CLI MPIEXEC WORK SCENE [RUN ARGS...]
      The run in one process (2 OpenMP threads), then under `mpiexec -n 2` and `-n 3` (one thread
      per rank): every CSV table byte for byte, summary.json value for value (but the keys that
      are the machine's: wall-clock times, rates, threads, ranks), every snapshot's datasets and
      the gas field's (gas_field.h5: spun up on z slabs over the ranks) must be identical.
  mpi_ranks.py restart CLI MPIEXEC WORK SCENE --time T --half H [RUN ARGS...]
      The run to T in one process, then split at H: the first part on R ranks (its checkpoint at
      the end), the rest restarted from it on R' ranks, for (R, R') = (2, 3), (3, 1), (1, 2): the
      tables and summary.json must be the whole run's (but the machine's keys and restart_step).
  mpi_ranks.py failure CLI MPIEXEC WORK SCENE
      Failures under `mpiexec -n 2`: a bad scene value (every rank fails alike) and an output folder
      only the first rank touches that cannot be made (a failure on one rank). Each must end every
      rank, within a timeout, with the one-process exit code and its message printed once.
"""
import json
import os
import subprocess
import sys

from run_outputs import snapshot_differences, table_differences
from sanitizer_env import mpi_rank_env

TIMEOUT = 600


def mpiexec(mpi, ranks):
    cmd = [mpi, "-n", str(ranks), "--oversubscribe"]
    if os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    return cmd


def run(cmd, threads):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OMP_PROC_BIND="false")
    if os.path.basename(cmd[0]) in ("mpiexec", "mpirun"):
        env = mpi_rank_env(env)
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=TIMEOUT)


def identity(cli, mpi, work, scene, args):
    base = ["run", scene, "-q"] + args   # with the checkpoint at the end: its gather runs too
    dirs = {}
    for ranks in (1, 2, 3):
        d = os.path.join(work, f"ranks{ranks}")
        cmd = [cli] + base + ["--out", d]
        r = run(cmd if ranks == 1 else mpiexec(mpi, ranks) + cmd, 2 if ranks == 1 else 1)
        if r.returncode != 0:
            sys.exit(f"FAIL: {ranks} rank(s) exited {r.returncode}:\n{r.stdout}\n{r.stderr}")
        with open(os.path.join(d, "summary.json")) as f:
            count = json.load(f)["ranks"]["count"]
        if count != ranks:
            sys.exit(f"FAIL: the run under mpiexec -n {ranks} reports {count} ranks (built without MPI?)")
        dirs[ranks] = d
    ref = dirs[1]
    tables = sorted(n for n in os.listdir(ref) if n.endswith((".csv", ".xdmf")))
    bad = []
    for ranks in (2, 3):
        d = dirs[ranks]
        bad += table_differences(ref, d, f"{ranks} ranks", ignore=())
        bad += [f"{ranks} ranks: {s}" for s in snapshot_differences(ref, d)]
    if bad:
        sys.exit("FAIL:\n  " + "\n  ".join(bad[:40]))
    print(f"identical on 1, 2 and 3 ranks: {len(tables)} tables and XDMF indexes, summary.json, "
          f"{len(os.listdir(os.path.join(ref, 'snapshots'))) if os.path.isdir(os.path.join(ref, 'snapshots')) else 0} snapshots")


def launched(cli, mpi, ranks, args):
    cmd = [cli] + args
    return run(cmd if ranks == 1 else mpiexec(mpi, ranks) + cmd, 2 if ranks == 1 else 1)


def restart(cli, mpi, work, scene, args):
    t_end = args[args.index("--time") + 1]
    half = args[args.index("--half") + 1]
    rest = [a for i, a in enumerate(args) if a not in ("--time", "--half") and (i == 0 or args[i - 1] not in ("--time", "--half"))]
    base = ["run", scene, "-q", "--snapshots", "0"] + rest
    whole = os.path.join(work, "whole")
    r = launched(cli, mpi, 1, base + ["--time", t_end, "--out", whole])
    if r.returncode != 0:
        sys.exit(f"FAIL: the whole run exited {r.returncode}:\n{r.stderr}")
    bad = []
    for first, second in ((2, 3), (3, 1), (1, 2)):
        d = os.path.join(work, f"split{first}to{second}")
        r = launched(cli, mpi, first, base + ["--time", half, "--out", d])
        if r.returncode == 0:
            r = launched(cli, mpi, second, base + ["--time", t_end, "--out", d, "--restart", os.path.join(d, "checkpoint.h5")])
        if r.returncode != 0:
            bad.append(f"{first} -> {second} ranks: exited {r.returncode}: {r.stderr.strip()[-400:]}")
            continue
        bad += table_differences(whole, d, f"{first} -> {second} ranks")
        print(f"checkpoint of {first} rank(s) continued on {second}: the whole run's tables")
    if bad:
        sys.exit("FAIL:\n  " + "\n  ".join(bad[:40]))


def failure(cli, mpi, work, scene):
    os.makedirs(work, exist_ok=True)
    blocker = os.path.join(work, "a-file")
    with open(blocker, "w") as f:
        f.write("not a folder\n")
    cases = [
        ("bad value", ["--set", "walls.vessel.e_n=1.5"], 2, "walls.vessel.e_n"),
        ("output folder on the first rank", ["--out", os.path.join(blocker, "out")], 4, "a-file"),
    ]
    bad = []
    for name, extra, code, needle in cases:
        cmd = [cli, "run", scene, "-n", "50", "--steps", "5", "--warmup", "0.001", "-q"]
        one = run(cmd + extra, 1)
        try:
            many = run(mpiexec(mpi, 2) + cmd + extra, 1)
        except subprocess.TimeoutExpired:
            bad.append(f"{name}: mpiexec -n 2 hung ({TIMEOUT} s)")
            continue
        lines = [l for l in many.stderr.splitlines() if l.startswith("spoutflow:")]
        if one.returncode != code:
            bad.append(f"{name}: one process exited {one.returncode}, expected {code}: {one.stderr.strip()}")
        if many.returncode != code:
            bad.append(f"{name}: mpiexec -n 2 exited {many.returncode}, expected {code}: {many.stderr.strip()}")
        if len(lines) != 1 or needle not in lines[0]:
            bad.append(f"{name}: expected one message naming {needle!r}, got {lines}")
        else:
            print(f"{name}: exit {many.returncode} on 2 ranks, one message: {lines[0]}")
    if bad:
        sys.exit("FAIL:\n  " + "\n  ".join(bad))


if __name__ == "__main__":
    if len(sys.argv) < 6 or sys.argv[1] not in ("identity", "restart", "failure"):
        sys.exit(__doc__)
    mode, cli, mpi, work, scene = sys.argv[1:6]
    if mode == "identity":
        identity(cli, mpi, work, scene, sys.argv[6:])
    elif mode == "restart":
        restart(cli, mpi, work, scene, sys.argv[6:])
    else:
        failure(cli, mpi, work, scene)
