#!/usr/bin/python3
"""The soak: >= 10^9 particle-steps of the flagship at the extremes, through the CLI (perf/soak.sh).

Every wall model x float and double x the analytic and the baked SDF, at time steps 10x and 100x
the flagship's (5e-3 and 5e-2 s against 5e-4 s) with every particle injected at 50 m/s, on the
analytic gas; each run must end with every particle active (none lost, none in the `error`
fate), zero particles inside a wall, and its truncated particle-steps (the impact and phi budget
of one particle-step ran out, docs/physics.md 4.8) counted against the path a particle travels in
a step. Then the energy check: e_n = e_t = 1 on every wall, no gas force (drag "none") and no
gravity, float and double: each particle's speed at the end (the particle snapshot) against its
50 m/s at injection, over >= 10^6 impacts in all (about 400 per particle at the defaults).

  perf/soak.sh [--cli build/release/bin/spoutflow] [--out DIR] [--particles N] [--steps S]
               [--energy-particles N] [--energy-steps S] [--quick]

Prints one table row per run and the totals; exits 1 when any run breaks a rule above.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(ROOT, "scenes", "wurster_analytic.toml")
WALLS = ("vessel", "tube_inner", "tube_outer", "tube_rims", "distributor", "top")
MODELS = ("fixed", "grant-tabakoff", "forder", "polynomial", "thornton-ning", "power-law", "hard-sphere",
          "sommerfeld-huber")
FLAGSHIP_DT = 5e-4
SPEED = 50.0
VELOCITY = "[30.0, 0.0, -40.0]"   # 50 m/s, down and out: the distributor and the vessel first


def wall_sets(model):
    out = []
    for w in WALLS:
        out += ["--set", f"walls.{w}.model=\"{model}\""]
        if model == "polynomial":   # a law that falls from 0.9 at grazing to 0.7 head-on, e_t 0.95
            out += ["--set", f"walls.{w}.en_coeffs=[0.9, -0.127]", "--set", f"walls.{w}.et_coeffs=[0.95]"]
    return out


def run(cli, args, out):
    cmd = [cli, "run", SCENE, "-q", "--out", out] + args
    env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "2"), OMP_PROC_BIND="false")
    t0 = time.monotonic()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.monotonic() - t0
    summary = None
    if os.path.exists(os.path.join(out, "summary.json")):
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
    return r, summary, wall


def extremes(a, bad):
    print(f"{'model':17s} {'real':6s} {'sdf':8s} {'dt/flagship':>11s} {'path/step m':>11s} {'particle-steps':>14s} "
          f"{'impacts':>11s} {'inside':>6s} {'lost':>4s} {'truncated':>10s} {'trunc. frac':>11s} {'p-s/s':>9s}")
    total = truncated_total = 0
    for model in MODELS:
        for real in ("float", "double"):
            for sdf in ("analytic", "baked"):
                for factor in (10, 100):
                    dt = FLAGSHIP_DT * factor
                    out = os.path.join(a.out, f"{model}-{real}-{sdf}-{factor}")
                    args = ["-n", str(a.particles), "--steps", str(a.steps), "--precision", real, "--warmup", "0",
                            "--snapshots", "0", "--set", f"run.dt={dt}", "--set", f"run.sample_interval={dt}",
                            "--set", f"statistics.series_interval={max(dt, 0.01)}",
                            "--set", f"injection.velocity={VELOCITY}", "--set", f"geometry.sdf=\"{sdf}\"",
                            "--set", "output.checkpoint=\"none\""] + wall_sets(model)
                    r, s, wall = run(a.cli, args, out)
                    name = f"{model} {real} {sdf} dt x{factor}"
                    if r.returncode != 0 or s is None:
                        bad.append(f"{name}: exit {r.returncode}: {r.stderr.strip()[-300:]}")
                        continue
                    steps = s["particles"] * s["steps"]
                    lost = s["particles"] - s["fates"].get("active", 0)
                    inside = s["wall_violations"]
                    trunc = s["truncated_particle_steps"]
                    if lost:
                        bad.append(f"{name}: {lost} particles not active: {s['fates']}")
                    if inside:
                        bad.append(f"{name}: {inside} particles inside a wall")
                    total += steps
                    truncated_total += trunc
                    print(f"{model:17s} {real:6s} {sdf:8s} {factor:11d} {SPEED * dt:11.3f} {steps:14.3e} "
                          f"{s['impacts']:11d} {inside:6d} {lost:4d} {trunc:10d} "
                          f"{trunc / steps:11.2e} {steps / wall:9.2e}", flush=True)
    return total, truncated_total


def energy(a, bad):
    import h5py
    import numpy as np
    print(f"\n{'energy: e_n = e_t = 1, no drag, no gravity':44s} {'impacts':>11s} {'max |v/50 - 1|':>15s} "
          f"{'mean |v/50 - 1|':>16s} {'inside':>6s} {'truncated':>10s}")
    impacts_total = 0
    for real in ("float", "double"):
        out = os.path.join(a.out, f"energy-{real}")
        args = ["-n", str(a.energy_particles), "--steps", str(a.energy_steps), "--precision", real, "--warmup", "0",
                "--set", f"run.dt={FLAGSHIP_DT}", "--set", f"injection.velocity={VELOCITY}",
                "--set", "particles.drag=\"none\"", "--set", "particles.gravity=0.0",
                "--set", "output.checkpoint=\"none\"", "--set", f"output.snapshot_particles={a.energy_particles}",
                "--snapshots", str(FLAGSHIP_DT * a.energy_steps)]
        for w in WALLS:
            args += ["--set", f"walls.{w}.model=\"fixed\"", "--set", f"walls.{w}.e_n=1.0", "--set", f"walls.{w}.e_t=1.0"]
        r, s, _ = run(a.cli, args, out)
        if r.returncode != 0 or s is None:
            bad.append(f"energy {real}: exit {r.returncode}: {r.stderr.strip()[-300:]}")
            continue
        snaps = sorted(os.listdir(os.path.join(out, "snapshots")))
        with h5py.File(os.path.join(out, "snapshots", snaps[-1]), "r") as f:
            v = np.sqrt(f["particles/vx"][()].astype(float) ** 2 + f["particles/vy"][()].astype(float) ** 2 +
                        f["particles/vz"][()].astype(float) ** 2)
        dev = np.abs(v / SPEED - 1.0)
        impacts = s["impacts"]   # every impact the push resolved
        impacts_total += impacts
        bound = 1e-3 if real == "float" else 1e-9
        if impacts < 1e6 and not a.quick:
            bad.append(f"energy {real}: only {impacts} impacts (>= 10^6 asked)")
        if dev.max() > bound:
            bad.append(f"energy {real}: a speed moved by {dev.max():.2e} of 50 m/s (bound {bound:.0e})")
        if s["wall_violations"]:
            bad.append(f"energy {real}: {s['wall_violations']} particles inside a wall")
        print(f"{real:44s} {impacts:11d} {dev.max():15.2e} {dev.mean():16.2e} {s['wall_violations']:6d} "
              f"{s['truncated_particle_steps']:10d}", flush=True)
    return impacts_total


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cli", default=os.path.join(ROOT, "build", "release", "bin", "spoutflow"))
    p.add_argument("--out", default="/tmp/spoutflow-soak")
    p.add_argument("--particles", type=int, default=20000)
    p.add_argument("--steps", type=int, default=800, help="steps per run (64 runs)")
    p.add_argument("--energy-particles", type=int, default=5000)
    p.add_argument("--energy-steps", type=int, default=2000)
    p.add_argument("--quick", action="store_true", help="a few particles and steps: checks the script, not the engine")
    a = p.parse_args()
    if a.quick:
        a.particles, a.steps, a.energy_particles, a.energy_steps = 200, 20, 200, 50
    bad = []
    t0 = time.monotonic()
    total, truncated = extremes(a, bad)
    impacts = energy(a, bad)
    print(f"\n{total:.3e} particle-steps at the extremes, {truncated} truncated ({truncated / max(total, 1):.2e}); "
          f"{impacts} impacts at e = 1; {time.monotonic() - t0:.0f} s")
    if bad:
        print("FAIL:\n  " + "\n  ".join(bad[:60]))
        sys.exit(1)


if __name__ == "__main__":
    main()
