#!/usr/bin/env python3
"""CTest driver for tools/plot_run.py: plots a small run's output (made by cli.small_run) headless,
with its HDF5 snapshots (or, if it has none, synthetic ones added to a copy) so the side view is drawn too, and checks
that every PNG exists and is non-empty; then that a folder which is not a spoutflow output is
refused with exit code 2 and a message. Exit 77 (CTest: skipped) when numpy, matplotlib or h5py
is missing.
  plot_run_test.py PLOT_SCRIPT RUN_OUTPUT WORK_DIR
  plot_run_test.py PLOT_SCRIPT --sweep SWEEP_OUTPUT WORK_DIR   (a sweep's folder, made by cli.sweep: sweep_vz.png)
"""
import os
import shutil
import subprocess
import sys

script, run_out, work = sys.argv[1:4]
try:
    import numpy as np
    import matplotlib  # noqa: F401
    import h5py
except ImportError as e:
    print(f"skipped: {e} (apt-get install python3-numpy python3-matplotlib python3-h5py)")
    sys.exit(77)

def check_png(p):
    if not os.path.isfile(p) or os.path.getsize(p) < 1000:
        sys.exit(f"{p}: missing or empty")
    with open(p, "rb") as f:
        if f.read(8) != b"\x89PNG\r\n\x1a\n":
            sys.exit(f"{p}: not a PNG")


if run_out == "--sweep":
    sweep_out, work = sys.argv[3:5]
    if not os.path.isfile(os.path.join(sweep_out, "sweep.json")):
        sys.exit(f"no sweep.json in {sweep_out}: cli.sweep must run first")
    r = subprocess.run([sys.executable, script, sweep_out, "--out", work], capture_output=True, text=True,
                       env=dict(os.environ, MPLBACKEND="Agg"))
    print(r.stdout, r.stderr)
    if r.returncode != 0:
        sys.exit(f"plot_run.py failed on the sweep with exit code {r.returncode}")
    check_png(os.path.join(work, "sweep_vz.png"))
    print("plots: sweep_vz.png")
    sys.exit(0)

if not os.path.isfile(os.path.join(run_out, "summary.json")):
    sys.exit(f"no summary.json in {run_out}: cli.small_run must run first")
shutil.rmtree(work, ignore_errors=True)
out = os.path.join(work, "run")
shutil.copytree(run_out, out)
# The small run writes real snapshots (the flagship's output.snapshot_interval); a run without
# any gets two synthetic ones, so the side view is drawn either way.
synthetic = not os.path.isdir(os.path.join(out, "snapshots"))
os.makedirs(os.path.join(out, "snapshots"), exist_ok=True)
rng = np.random.default_rng(1)
for step, t in ((100, 0.05), (1200, 0.6)) if synthetic else ():   # the plot must use the last one
    with h5py.File(os.path.join(out, "snapshots", f"particles_{step:06d}.h5"), "w") as f:
        n = 500
        g = f.create_group("particles")
        for k, v in (("x", rng.uniform(-0.07, 0.07, n)), ("y", rng.uniform(-0.07, 0.07, n)), ("z", rng.uniform(0, 0.6, n)),
                     ("vx", rng.normal(0, 0.1, n)), ("vy", rng.normal(0, 0.1, n)), ("vz", rng.normal(0, 1, n))):
            g.create_dataset(k, data=v.astype("f8"))
        g.create_dataset("id", data=np.arange(n, dtype="i8"))
        g.create_dataset("zone", data=np.zeros(n, dtype="i1"))
        g.create_dataset("last_wall", data=np.full(n, -1, dtype="i1"))
        f.attrs["time"] = t

env = dict(os.environ, MPLBACKEND="Agg")
env.pop("DISPLAY", None)
r = subprocess.run([sys.executable, script, out], capture_output=True, text=True, env=env)
print(r.stdout, r.stderr)
if r.returncode != 0:
    sys.exit(f"plot_run.py failed with exit code {r.returncode}")
expected = ["vz_profiles.png", "vz_distributions.png", "cycle_time.png", "residence_time.png", "impacts.png", "impacts_by_zone.png",
            "concentration.png", "snapshot_side_view.png"]
for name in expected:
    check_png(os.path.join(out, "plots", name))
# Not an output folder: exit code 2 and a message naming the folder.
bad = subprocess.run([sys.executable, script, work], capture_output=True, text=True, env=env)
if bad.returncode != 2 or "not a spoutflow output folder" not in bad.stderr:
    sys.exit(f"a non-output folder gave exit {bad.returncode}: {bad.stderr}")
# --help works
h = subprocess.run([sys.executable, script, "--help"], capture_output=True, text=True, env=env)
if h.returncode != 0 or "OUTDIR" not in h.stdout:
    sys.exit("--help failed")
print("plots:", ", ".join(expected))
