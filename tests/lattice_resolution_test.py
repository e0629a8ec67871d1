#!/usr/bin/env python3
"""perf/lattice_resolution.py: its numerics against analytic references, then the script end to end (tiny).

  lattice_resolution_test.py SCRIPT CLI SCENE WORK

1. observed_order(): on f(N) = f0 + C N^-p (the exact form Richardson extrapolation assumes) with
   unequal refinement ratios, it must return p and f0 to 1e-8, and refuse oscillating sequences
   and differences within the noise.
2. centreline(): on a synthetic gas_field.h5 whose u_z is linear in x, y and z (which trilinear
   interpolation reproduces exactly) it must return u_z(0, 0, z) at every station.
3. The script on SCENE at three coarse levels: it must write its section (between the markers)
   into a copy of TRADEOFF.md, keep the rest of that file, and draw the figure.
Exit 77 (skipped) without h5py/numpy.
"""
import importlib.util
import os
import shutil
import subprocess
import sys


def load(path):
    spec = importlib.util.spec_from_file_location("lattice_resolution", path)
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def check(cond, what):
    if not cond:
        sys.exit("FAILED: " + what)
    print("ok:", what)


def order_cases(lr):
    for p, f0, C, levels in [(2.0, 3.0, 5.0, (24, 32, 40)), (1.3, -0.25, 40.0, (16, 20, 32)), (0.7, 12.0, -9.0, (20, 24, 48))]:
        rows = [{"n": n, "v": f0 + C * n ** -p} for n in levels]
        res, why = lr.observed_order(rows, lambda r: r["v"], lambda r: 0.0)
        check(res is not None, f"order found for p = {p} on {levels} ({why})")
        check(abs(res[0] - p) < 1e-8, f"p = {res[0]:.10f}, exact {p}")
        check(abs(res[1] - f0) < 1e-8 * max(1.0, abs(f0)), f"Richardson estimate {res[1]:.10f}, exact {f0}")
        gci = 1.25 * abs((rows[2]["v"] - rows[1]["v"]) / rows[2]["v"]) / ((levels[2] / levels[1]) ** p - 1)
        check(abs(res[2] - gci) < 1e-9, f"GCI {res[2]:.6g} = 1.25 |e21| / (r21^p - 1) = {gci:.6g}")
    osc = [{"n": 16, "v": 1.0}, {"n": 24, "v": 1.2}, {"n": 32, "v": 1.1}]
    res, why = lr.observed_order(osc, lambda r: r["v"], lambda r: 0.0)
    check(res is None and why == "oscillates", f"oscillating sequence refused ({why})")
    noisy = [{"n": 16, "v": 1.0}, {"n": 24, "v": 1.1}, {"n": 32, "v": 1.15}]
    res, why = lr.observed_order(noisy, lambda r: r["v"], lambda r: 0.05)
    check(res is None and "noise" in why, f"differences within the noise refused ({why})")


def centreline_case(lr, work):
    import h5py
    import numpy as np
    nx, ny, nz, dx = 6, 5, 70, 0.01
    origin = (-0.03, -0.02, -0.01)
    x = origin[0] + (np.arange(nx) + 0.5) * dx
    y = origin[1] + (np.arange(ny) + 0.5) * dx
    z = origin[2] + (np.arange(nz) + 0.5) * dx
    Z, Y, X = np.meshgrid(z, y, x, indexing="ij")   # (nz, ny, nx): x fastest in the flat array
    uz = 2.0 + 3.0 * X - 1.5 * Y + 40.0 * Z
    path = os.path.join(work, "field.h5")
    with h5py.File(path, "w") as h:
        for k, v in dict(nx=nx, ny=ny, nz=nz, dx=dx, origin_x=origin[0], origin_y=origin[1], origin_z=origin[2]).items():
            h.attrs[k] = v
        h["gas/uz"] = uz.reshape(-1)
    got = lr.centreline(path)
    want = [2.0 + 40.0 * zz for zz in lr.HEIGHTS]
    check(all(abs(g - w) < 1e-9 for g, w in zip(got, want)), f"centreline of a linear field: {got[:3]}... = {want[:3]}...")


def end_to_end(script, cli, scene, work):
    tradeoff = os.path.join(work, "TRADEOFF.md")
    with open(tradeoff, "w") as f:
        f.write("# the trade table\n\nkept text\n")
    fig = os.path.join(work, "lr.png")
    cmd = [sys.executable, script, "--levels", "12,14,16", "--particles", "300", "--time", "0.3", "--warmup", "0.1",
           "--threads", "1", "--cli", cli, "--scene", scene, "--work", os.path.join(work, "runs"), "--tradeoff", tradeoff,
           "--figure", fig]
    r = subprocess.run(cmd, capture_output=True, text=True)
    check(r.returncode == 0, f"the script ran ({r.returncode}): {r.stderr[-2000:]}")
    text = open(tradeoff).read()
    check(text.startswith("# the trade table\n\nkept text\n"), "the rest of TRADEOFF.md kept")
    check(text.count("<!-- lattice-resolution:") == 1 and text.count("<!-- /lattice-resolution -->") == 1, "one section")
    for n in (12, 14, 16):
        check(f"\n| {n} | " in text, f"a row for {n} cells across")
    check("Recommendation" in text, "a recommendation")
    check(os.path.getsize(fig) > 10000, "the figure drawn")
    # run again over the same outputs: the section is replaced, not appended
    r = subprocess.run(cmd + ["--reuse"], capture_output=True, text=True)
    check(r.returncode == 0 and open(tradeoff).read().count("<!-- lattice-resolution:") == 1, "rerun replaces the section")


def main():
    script, cli, scene, work = sys.argv[1:5]
    try:
        import h5py  # noqa: F401
        import numpy  # noqa: F401
        import matplotlib  # noqa: F401
    except ImportError as e:
        print(f"skipped: {e}")
        sys.exit(77)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    lr = load(script)
    order_cases(lr)
    centreline_case(lr, work)
    end_to_end(script, cli, scene, work)


if __name__ == "__main__":
    main()
