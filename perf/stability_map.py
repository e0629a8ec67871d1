#!/usr/bin/env python3
"""perf/stability_map.py: where the flagship's lattice jet stays stable, for each collision operator.

The flagship (scenes/wurster.toml) with its gas solved for a fixed gas time (--gas-time s: spin-up
without early stop, then a 0.05 s average without a tolerance) at every combination of
lattice.collision x lattice.cells_across x lattice.smagorinsky x lattice.mach_limit given. A point
is stable when the run ends normally: the field check (finite, Mach <= 0.5, |rho - 1| <= 0.1 at
every check; docs/physics.md 5.6) held throughout. An unstable point is reported with the
engine's own message (the lattice step and what broke). Stable points also give the tube gas
u_z the average found and the cost (spin-up wall s, MLUPS).

  /usr/bin/python3 perf/stability_map.py [--collisions trt,regularized] [--cells 24,32]
      [--smagorinsky 0.05,0.1,0.18] [--mach 0.08,0.15] [--gas-time 0.4] [--threads 2]
      [--work DIR] [--reuse] [--cli build/release/bin/spoutflow]
Prints a markdown table (the one in perf/RESULTS.md); --reuse keeps the points already in DIR.
Every point runs with lattice.stability_refusals = "off": the map is what those refusals are
made of, so it must run the setups they refuse.
"""
import argparse
import itertools
import json
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def point(args, op, n, cs, mach):
    """One gas run; a dict with the outcome."""
    tag = f"{op}-{n}-cs{cs}-m{mach}"
    out = os.path.join(args.work, tag)
    done = os.path.join(out, "point.json")
    if args.reuse and os.path.exists(done):
        with open(done) as f:
            return json.load(f)
    sets = {"lattice.collision": f'"{op}"', "lattice.cells_across": n, "lattice.smagorinsky": cs,
            "lattice.mach_limit": mach, "lattice.spinup_time": round(max(args.gas_time - 0.05, 0.0), 6),
            "lattice.steady_tolerance": 0.0, "lattice.average_time": 0.05, "lattice.average_tolerance": 0.0,
            "lattice.stability_refusals": '"off"'}
    cmd = [args.cli, "run", args.scene, "--out", out, "--quiet", "--snapshots", "0", "--threads", str(args.threads),
           "--particles", "1000", "--time", "0.002", "--warmup", "0"]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v}"]
    print(f"  {tag}: {' '.join(cmd[1:])}", file=sys.stderr, flush=True)
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    res = {"collision": op, "cells": n, "smagorinsky": cs, "mach_limit": mach, "wall_s": time.time() - t0,
           "exit": r.returncode}
    if r.returncode == 0:
        with open(os.path.join(out, "summary.json")) as f:
            L = json.load(f)["lattice"]
        res.update(stable=True, tube_uz=L["average"]["zones"]["draft_tube"]["gas_uz_m_per_s"],
                   spinup_s=L["spinup_wall_s"], mlups=L["spinup_mlups"], tau=L["tau"],
                   steps=L["spinup_steps"] + L["average_steps"], dt=L["dt_s"])
    else:
        msg = (r.stderr.strip().splitlines() or ["(no message)"])[-1]
        m = re.search(r"at step (\d+): (max Mach [0-9.e+-]+|max density deviation \|rho - 1\| = [0-9.e+-]+|"
                      r"\d+ cells with a non-finite density or velocity)", msg)
        res.update(stable=False, message=msg, step=int(m.group(1)) if m else None, what=m.group(2) if m else msg)
    os.makedirs(out, exist_ok=True)
    with open(done, "w") as f:
        json.dump(res, f)
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--collisions", default="trt,regularized")
    ap.add_argument("--cells", default="24,32")
    ap.add_argument("--smagorinsky", default="0.05,0.1,0.18")
    ap.add_argument("--mach", default="0.08,0.15")
    ap.add_argument("--gas-time", type=float, default=0.4, help="s of gas solved per point (>= 0.05)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--work", default=os.path.join(ROOT, "build", "stability_map"))
    ap.add_argument("--reuse", action="store_true")
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes", "wurster.toml"))
    ap.add_argument("--cli", default=os.path.join(ROOT, "build", "release", "bin", "spoutflow"))
    args = ap.parse_args()
    if args.gas_time < 0.05:
        ap.error(f"--gas-time {args.gas_time}: must be >= 0.05 s (the average alone is 0.05 s)")
    if not os.access(args.cli, os.X_OK):
        ap.error(f"--cli {args.cli}: not an executable (build first: cmake --build build/release)")
    os.makedirs(args.work, exist_ok=True)
    ops = args.collisions.split(",")
    grid = itertools.product([int(x) for x in args.cells.split(",")], [float(x) for x in args.smagorinsky.split(",")],
                             [float(x) for x in args.mach.split(",")], ops)
    rows = [point(args, op, n, cs, m) for n, cs, m, op in grid]
    print(f"Gas time per point {args.gas_time} s; stable = the field check held at every check "
          f"(finite, Mach <= 0.5, |rho - 1| <= 0.1).\n")
    print("| cells | C_s | mach_limit | tau - 1/2 | collision | outcome | tube gas u_z m/s | spin-up s | MLUPS |")
    print("|--:|--:|--:|--:|:--|:--|--:|--:|--:|")
    for r in rows:
        tau = f"{r['tau'] - 0.5:.1e}" if "tau" in r else "-"
        if r["stable"]:
            print(f"| {r['cells']} | {r['smagorinsky']} | {r['mach_limit']} | {tau} | {r['collision']} | stable "
                  f"({r['steps']} steps) | {r['tube_uz']:.2f} | {r['spinup_s']:.0f} | {r['mlups']:.1f} |")
        else:
            at = f"step {r['step']}: {r['what']}" if r.get("step") else r["what"]
            print(f"| {r['cells']} | {r['smagorinsky']} | {r['mach_limit']} | {tau} | {r['collision']} | "
                  f"**unstable** ({at}) | - | {r['wall_s']:.0f} (wall) | - |")


if __name__ == "__main__":
    main()
