#!/usr/bin/python3
"""cli_fit.py: `spoutflow fit` recovers a wall coefficient from a synthetic measurement.

A run of the analytic scene with the distributor's e_n = 0.55 (seed 7) is the "measurement": its
annulus mean v_z, with its own standard error (the 95 % batch-means half-width over t(0.975, b-1))
as sigma. `spoutflow fit` with another seed (11), so that the measurement's noise is not the fit's,
must put the distributor's e_n within its stated 95 % interval of 0.55, with an interval narrow
enough to say something (under 0.15, a quarter of the 0.6 searched); the fitted scene it writes must validate
and set the fitted value. Bad targets and bounds are refused before any run.
Usage: cli_fit.py SPOUTFLOW SCENE WORK
"""
import json
import os
import shutil
import subprocess
import sys

# Student's t, two-sided 95 %, by degrees of freedom (batches - 1; a run uses 10 to 30 batches)
T975 = {9: 2.262, 10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 16: 2.120, 17: 2.110,
        18: 2.101, 19: 2.093, 20: 2.086, 21: 2.080, 22: 2.074, 23: 2.069, 24: 2.064, 25: 2.060, 26: 2.056,
        27: 2.052, 28: 2.048, 29: 2.045}


def run(args, expect=0):
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != expect:
        sys.exit(f"cli_fit: {' '.join(args)}: exit {p.returncode}, expected {expect}\n{p.stdout}\n{p.stderr}")
    return p


def main():
    cli, scene, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    common = [scene, "-n", "800", "--time", "2", "--warmup", "1", "--threads", "1", "--quiet"]
    truth = 0.55
    run([cli, "run", *common, "--seed", "7", "--set", f"walls.distributor.e_n={truth}", "--out", f"{work}/target"])
    with open(f"{work}/target/summary.json") as f:
        s = json.load(f)
    series = s["steady_state"]["series"]["annulus_vz"]
    if not series["interval_valid"] or series["batches"] - 1 not in T975:
        sys.exit(f"cli_fit: the target run has no usable interval: {series}")
    measured = s["zones"]["annulus"]["mean_vz_m_per_s"]
    sigma = series["half_width_95"] / T975[series["batches"] - 1]
    target = f"annulus.mean_vz={measured!r}+-{sigma!r}"

    fit = run([cli, "fit", *common, "--seed", "11", "--target", target, "--free", "walls.distributor.e_n=0.3:0.9",
               "--grid", "4", "--refine", "2", "--out", f"{work}/fit"])
    with open(f"{work}/fit/fit/fit.json") as f:
        r = json.load(f)
    p = r["parameters"][0]
    print(f"cli_fit: measured {measured:.4f} +- {sigma:.4f} m/s at e_n = {truth}; fitted e_n = {p['value']:.4f} "
          f"+- {p['ci95']} (95 %), {r['runs']} runs")
    if p["keys"] != ["walls.distributor.e_n"] or p["ci95"] is None:
        sys.exit(f"cli_fit: fit.json parameters: {p}\n{fit.stdout}")
    if abs(p["value"] - truth) > p["ci95"] or not 0 < p["ci95"] < 0.15:
        sys.exit(f"cli_fit: the fit does not recover e_n = {truth} within its interval: {p}\n{fit.stdout}")
    if r["runs"] != 4 + 2 * 3 + 1 or len(os.listdir(f"{work}/fit/fit")) != r["runs"] + 3:
        sys.exit(f"cli_fit: expected 11 runs, a folder each, fit.csv, fit.json and fitted.toml: {os.listdir(f'{work}/fit/fit')}")
    # Each run's folder is a run with its e_n applied at the distributor.
    best = r["best_folder"]
    with open(f"{work}/fit/fit/{best}/summary.json") as f:
        applied = json.load(f)["walls"]["distributor"]["mean_e_n"]
    if abs(applied - p["value"]) > 1e-6 * abs(p["value"]):   # summary.json rounds to 6 digits
        sys.exit(f"cli_fit: {best} applied e_n {applied} at the distributor, the fit reports {p['value']}")
    fitted = f"{work}/fit/fit/fitted.toml"
    with open(fitted) as f:
        text = f.read()
    if f"walls.distributor.e_n = {p['value']!r}\n" not in text:   # fit.json and the scene: the same shortest decimal
        sys.exit(f"cli_fit: {fitted} does not set the fitted value {p['value']}:\n{text}")
    run([cli, "validate", fitted])

    # Refused before anything runs: a target without its sigma, a bound outside the key's range.
    bad = run([cli, "fit", *common, "--target", "annulus.mean_vz=-0.3", "--free", "walls.distributor.e_n",
               "--out", f"{work}/bad"], expect=2)
    if "must be VALUE+-SIGMA" not in bad.stderr:
        sys.exit(f"cli_fit: a target without sigma: {bad.stderr}")
    bad = run([cli, "fit", *common, "--target", target, "--free", "walls.distributor.e_n=0.3:1.5", "--out", f"{work}/bad"],
              expect=2)
    if "walls.distributor.e_n = 1.5: must be >= 0 and <= 1" not in bad.stderr or os.path.exists(f"{work}/bad/fit/run_000"):
        sys.exit(f"cli_fit: a bound outside the key's range: {bad.stderr}")
    print("cli_fit: ok")


if __name__ == "__main__":
    main()
