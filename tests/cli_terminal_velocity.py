#!/usr/bin/env python3
"""CTest driver: the terminal velocity of one core in still air, end to end through the CLI.
Runs SCENE (tests/scenes/terminal_core.toml: one core dropped from rest, measured once it has
reached terminal velocity), reads summary.json and compares the core's mean v_z over the measured
window with the Schiller-Naumann terminal velocity solved here, by bisection on the force balance
    3 rho_g C_D(Re) v^2 / (4 (rho_p - rho_g) g d) = 1,  C_D = 24/Re (1 + 0.15 Re^0.687) (Re <= 1000),
independently of the engine's drag code, to a relative 1e-4. A wrong gravity, buoyancy or drag
law moves it by far more (half the gravity: v_t = 0.30 m/s instead of 0.55).
  cli_terminal_velocity.py CLI SCENE OUT
"""
import json
import os
import shutil
import subprocess
import sys
import tomllib

cli, scene, out = sys.argv[1:4]
with open(scene, "rb") as f:
    s = tomllib.load(f)
rho_g, mu = s["gas"]["density"], s["gas"]["viscosity"]
rho_p, d, g = s["particles"]["density"], s["particles"]["diameter"], s["particles"]["gravity"]


def residual(v):
    re = rho_g * v * d / mu
    cd = 24.0 / re * (1.0 + 0.15 * re**0.687) if re <= 1000.0 else 0.44
    return 3.0 * rho_g * cd * v * v / (4.0 * (rho_p - rho_g) * g * d) - 1.0


lo, hi = 1e-9, 100.0
for _ in range(200):
    mid = 0.5 * (lo + hi)
    if residual(mid) < 0:
        lo = mid
    else:
        hi = mid
v_t = 0.5 * (lo + hi)

shutil.rmtree(out, ignore_errors=True)
r = subprocess.run([cli, "run", scene, "--quiet", "--threads", "1", "--out", out], capture_output=True, text=True)
if r.returncode != 0:
    sys.exit(f"spoutflow run failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
with open(os.path.join(out, "summary.json")) as f:
    summary = json.load(f)
zones = summary["zones"]
n = sum(z["particle_samples"] for z in zones.values())
if n < 50:
    sys.exit(f"only {n} particle-samples in the measured window: the core left it or the window is empty")
vz = sum(z["particle_samples"] * z["mean_vz_m_per_s"] for z in zones.values()) / n
rel = abs(-vz - v_t) / v_t
print(f"terminal velocity: run {-vz:.7f} m/s over {n} samples, Schiller-Naumann {v_t:.7f} m/s, relative {rel:.2e}")
if not rel < 1e-4:
    sys.exit(f"the core falls at {-vz} m/s, not at the terminal velocity {v_t} m/s (relative {rel:.2e} >= 1e-4)")
