#!/usr/bin/env python3
"""perf/lattice_resolution.py: grid convergence of the flagship's lattice gas, and of what the particles do in it.

The flagship (scenes/wurster.toml) at several lattice resolutions (lattice.cells_across), everything
else as the scene has it. Each level runs twice:
  1. the gas: spin-up and averaging to the scene's tolerance (a 4-step particle run that writes
     gas_field.h5); its wall time is the lattice's cost;
  2. the particles in that frozen field (lattice.field_file), --particles over --time s.
Per level: zone gas u_z (with the averaging window's 95 % half-width), the jet's centreline u_z
over height (read from gas_field.h5), the delivered inflows, the particles' tube and annulus v_z
and circulation rate (95 % batch-means half-widths from summary.json), the mean cycle time, and
the costs (spin-up s, MLUPS, particle-steps/s, the sampler's bytes).

For each quantity the three finest levels give the observed order p and a Richardson estimate
when the sequence is monotone and both differences exceed the statistical noise (Celik et al.
2008, "Procedure for estimation and reporting of uncertainty due to discretization in CFD
applications", J. Fluids Eng. 130, 078001: p from the fixed-point iteration for unequal
refinement ratios, GCI_fine = 1.25 |(f1 - f2)/f1| / (r21^p - 1)).

Writes perf/lattice_resolution.png and the "Lattice resolution" section of perf/TRADEOFF.md
(between its markers, which perf/tradeoff.py keeps), and prints the tables.

  /usr/bin/python3 perf/lattice_resolution.py [--levels 16,20,24,32,40] [--particles 50000]
      [--time 15] [--warmup 7] [--threads 2] [--reuse] [--work DIR]
--reuse keeps a level's outputs already in DIR (the gas and the particle runs are resumable; a level
that failed, e.g. a jet that went unstable, is remembered in its folder's failed.txt).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BEGIN, END = "<!-- lattice-resolution: written by perf/lattice_resolution.py -->", "<!-- /lattice-resolution -->"
ZONES = ["draft_tube", "annulus", "gap", "fountain"]
HEIGHTS = [0.005, 0.015, 0.03, 0.06, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4]   # m above the distributor, centreline stations


def run(args, out, extra, label):
    """One spoutflow run into `out` (kept with --reuse when its summary exists); its summary and wall s."""
    summary, failed = os.path.join(out, "summary.json"), os.path.join(out, "failed.txt")
    if args.reuse and os.path.exists(failed):   # a level that failed stays failed (an unstable jet: rerunning costs as much)
        with open(failed) as f:
            return None, float("nan"), f.read().strip()
    if args.reuse and os.path.exists(summary):
        with open(summary) as f:
            s = json.load(f)
        return s, s.get("_wall_s", float("nan")), None
    cmd = [args.cli, "run", args.scene, "--out", out, "--quiet", "--snapshots", "0", "--threads", str(args.threads)] + extra
    print(f"  {label}: {' '.join(cmd[1:])}", flush=True)
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.time() - t0
    if r.returncode not in (0, 3):   # 3: particles lost to numerical failure, a result the table reports
        why = (r.stderr.strip().splitlines() or ["(no message)"])[-1] + f" (exit {r.returncode}, after {wall:.0f} s)"
        os.makedirs(out, exist_ok=True)
        with open(failed, "w") as f:
            f.write(why + "\n")
        return None, wall, why
    with open(summary) as f:
        s = json.load(f)
    s["_wall_s"] = wall
    with open(summary, "w") as f:   # the command's wall time, for --reuse
        json.dump(s, f)
    return s, wall, None


def centreline(field_path):
    """The gas u_z on the vessel axis (x = y = 0) at HEIGHTS, trilinear between cell centres."""
    import h5py
    import numpy as np
    with h5py.File(field_path, "r") as h:
        a = h.attrs
        nx, ny, nz, dx = int(a["nx"]), int(a["ny"]), int(a["nz"]), float(a["dx"])
        o = [float(a["origin_x"]), float(a["origin_y"]), float(a["origin_z"])]
        uz = np.asarray(h["gas/uz"]).reshape(nz, ny, nx)   # x fastest
    out = []
    for z in HEIGHTS:
        gx, gy, gz = (0.0 - o[0]) / dx - 0.5, (0.0 - o[1]) / dx - 0.5, (z - o[2]) / dx - 0.5
        i, j, k = int(math.floor(gx)), int(math.floor(gy)), int(math.floor(gz))
        tx, ty, tz = gx - i, gy - j, gz - k
        v = 0.0
        for di, wx in ((0, 1 - tx), (1, tx)):
            for dj, wy in ((0, 1 - ty), (1, ty)):
                for dk, wz in ((0, 1 - tz), (1, tz)):
                    v += wx * wy * wz * float(uz[k + dk, j + dj, i + di])
        out.append(v)
    return out


def cycle_se(c):
    """Standard error of the mean cycle time from its histogram (cycles taken as independent: a lower bound)."""
    d = c.get("cycle_time", {})
    n, w, hist = d.get("count", 0), d.get("bin_width_s", 0.0), d.get("histogram", [])
    if n < 2 or not hist:
        return float("nan")
    mids = [(k + 0.5) * w for k in range(len(hist))]
    mean = sum(m * h for m, h in zip(mids, hist)) / n
    var = sum(h * (m - mean) ** 2 for m, h in zip(mids, hist)) / (n - 1)
    return 1.96 * math.sqrt(var / n)


def level(args, n):
    """Both runs of one level; a dict of what the tables need, or the failure's message."""
    base = ["--set", f"lattice.cells_across={n}"]
    gas_out = os.path.join(args.work, f"gas-{n}")
    gs, gas_wall, why = run(args, gas_out, base + ["--particles", "1000", "--time", "0.002", "--warmup", "0"],
                            f"gas, {n} cells across")
    if gs is None:
        return {"n": n, "failed": why}
    field = os.path.join(gas_out, "gas_field.h5")
    ps, _, why = run(args, os.path.join(args.work, f"particles-{n}"),
            base + ["--set", f'lattice.field_file="{field}"', "--particles", str(args.particles), "--time",
                    str(args.time), "--warmup", str(args.warmup)], f"particles, {n} cells across")
    if ps is None:
        return {"n": n, "failed": why}
    L = gs["lattice"]
    av = L["average"]
    ser = ps["steady_state"]["series"]
    c = ps["circulation"]
    nan = float("nan")

    def series(name, zone=None):
        """(mean, half-width) of a steady-state series; NaN where the zone held no particle (no value to compare)."""
        x = ser[name]
        if zone is not None and ps["zones"][zone]["particle_samples"] == 0:
            return nan, nan
        return x["mean"], (x["half_width_95"] if x["interval_valid"] else nan)
    tube, tube_hw = series("tube_vz", "draft_tube")
    ann, ann_hw = series("annulus_vz", "annulus")
    circ, circ_hw = series("circulation_rate")
    return {
        "n": n, "cells": L["cells"], "fluid": L["fluid_cells"], "dx": L["dx_m"], "dt": L["dt_s"],
        "gas": {z: av["zones"][z]["gas_uz_m_per_s"] for z in ZONES},
        "gas_hw": {z: av["zones"][z]["half_width_95_m_per_s"] for z in ZONES},
        "met": av["tolerance_met"], "avg_time": av["window_s"], "restarts": av["restarts"],
        "centre": centreline(field),
        "nozzle": L["inlet_flow_m3_per_s"]["nozzle_delivered"], "dist": L["inlet_flow_m3_per_s"]["distributor_delivered"],
        "nozzle_spec": L["inlet_flow_m3_per_s"]["nozzle_specified"], "dist_spec": L["inlet_flow_m3_per_s"]["distributor_specified"],
        "nozzle_scale": L["inlet_flow_m3_per_s"]["nozzle_velocity_scale"],
        "dist_scale": L["inlet_flow_m3_per_s"]["distributor_velocity_scale"],
        "tube": tube, "tube_hw": tube_hw, "annulus": ann, "annulus_hw": ann_hw, "circ": circ, "circ_hw": circ_hw,
        "cycle": c["cycle_time"]["mean_s"] if c["cycle_time"]["count"] > 0 else nan, "cycle_hw": cycle_se(c),
        "spinup_s": L["spinup_wall_s"], "mlups": L["spinup_mlups"], "gas_updates": (L["spinup_steps"] + L["average_steps"]) * L["cells"][0] * L["cells"][1] * L["cells"][2],
        "gas_wall": gas_wall, "rate": ps["particle_steps_per_s"], "push_wall": ps["wall_clock_s"],
        "sampler_mb": 3 * 8 * L["cells"][0] * L["cells"][1] * L["cells"][2] / 1e6,
        "inside": ps["wall_violations"], "lost": ps["fates"]["error"],
    }


def observed_order(levels, f, noise):
    """Celik et al. (2008) on the three finest levels: (p, f_extrapolated, GCI_fine) or the reason there is none."""
    (n1, f1, e1), (n2, f2, e2), (n3, f3, e3) = [(r["n"], f(r), noise(r)) for r in levels[-1:-4:-1]]
    if not all(v == v for v in (f1, f2, f3)):
        return None, "a level without a value"
    d21, d32 = f2 - f1, f3 - f2
    if not all(e == e for e in (e1, e2, e3)):
        return None, "a level without an interval"
    tol21, tol32 = math.hypot(e1, e2), math.hypot(e2, e3)
    if abs(d21) <= tol21 or abs(d32) <= tol32:
        return None, "a difference within the noise"
    if d21 * d32 < 0:
        return None, "oscillates"
    r21, r32 = n1 / n2, n2 / n3
    p = 1.0
    for _ in range(200):   # p = |ln|d32/d21| + q(p)| / ln r21, q(p) = ln((r21^p - 1)/(r32^p - 1)) (s = +1: monotone)
        q = math.log((r21 ** p - 1) / (r32 ** p - 1))
        p_new = abs(math.log(abs(d32 / d21)) + q) / math.log(r21)
        if abs(p_new - p) < 1e-10:
            break
        p = p_new
    ext = (r21 ** p * f1 - f2) / (r21 ** p - 1)
    gci = 1.25 * abs((f1 - f2) / f1) / (r21 ** p - 1) if f1 else float("nan")
    return (p, ext, gci), None


def fmt(v, hw=None, digits=3):
    if v is None or v != v:
        return "–"
    s = f"{v:+.{digits}f}"
    return s + (f" ± {hw:.{digits}f}" if hw is not None and hw == hw else "")


def tables(ok, args):
    md = []
    md.append("| cells across | dx (mm) | lattice | tube gas u_z | annulus gas u_z | gap gas u_z | fountain gas u_z "
              "| nozzle flow (L/s, velocity x) | distributor flow (L/s, x) | window (s, met) |")
    md.append("|--:|--:|:--|--:|--:|--:|--:|--:|--:|:--|")
    for r in ok:
        c = r["cells"]
        md.append(f"| {r['n']} | {1e3 * r['dx']:.2f} | {c[0]}x{c[1]}x{c[2]} | "
                  + " | ".join(fmt(r["gas"][z], r["gas_hw"][z]) for z in ZONES)
                  + f" | {1e3 * r['nozzle']:.3f} (x {r['nozzle_scale']:.3f}) | {1e3 * r['dist']:.3f} (x {r['dist_scale']:.3f}) "
                  f"| {r['avg_time']:.3f}, "
                  f"{'met' if r['met'] else 'NOT met'} |")
    md += ["", "Jet centreline gas u_z (m/s) over height above the distributor:", ""]
    md.append("| cells across | " + " | ".join(f"{1e3 * z:.0f} mm" for z in HEIGHTS) + " |")
    md.append("|--:|" + "--:|" * len(HEIGHTS))
    for r in ok:
        md.append(f"| {r['n']} | " + " | ".join(f"{v:.2f}" for v in r["centre"]) + " |")
    md += ["", f"Particles ({args.particles} cores, {args.time} s, statistics from {args.warmup} s; 95 % intervals):", ""]
    md.append("| cells across | tube v_z (m/s) | annulus v_z (m/s) | circulation (1/s) | mean cycle (s) | in walls | lost "
              "| gas: cell updates | gas: spin-up + averaging (s) | MLUPS | particle-steps/s | push wall (s) | sampler (MB) |")
    md.append("|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
    for r in ok:
        md.append(f"| {r['n']} | {fmt(r['tube'], r['tube_hw'])} | {fmt(r['annulus'], r['annulus_hw'])} | "
                  f"{fmt(r['circ'], r['circ_hw'], 0)} | {fmt(r['cycle'], r['cycle_hw'])} | {r['inside']} | {r['lost']} | "
                  f"{r['gas_updates']:.3g} | {r['spinup_s']:.1f} | {r['mlups']:.1f} | {r['rate']:.3g} | {r['push_wall']:.1f} | {r['sampler_mb']:.2f} |")
    return md


def convergence(ok):
    quantities = [("tube gas u_z", lambda r: r["gas"]["draft_tube"], lambda r: r["gas_hw"]["draft_tube"]),
                  ("annulus gas u_z", lambda r: r["gas"]["annulus"], lambda r: r["gas_hw"]["annulus"]),
                  ("centreline u_z at 100 mm", lambda r: r["centre"][HEIGHTS.index(0.1)], lambda r: 0.0),
                  ("centreline u_z at 300 mm", lambda r: r["centre"][HEIGHTS.index(0.3)], lambda r: 0.0),
                  ("particle tube v_z", lambda r: r["tube"], lambda r: r["tube_hw"]),
                  ("particle annulus v_z", lambda r: r["annulus"], lambda r: r["annulus_hw"]),
                  ("circulation rate", lambda r: r["circ"], lambda r: r["circ_hw"]),
                  ("mean cycle time", lambda r: r["cycle"], lambda r: r["cycle_hw"])]
    fine = ok[-3:]
    md = [f"Observed order on the three finest levels ({', '.join(str(r['n']) for r in fine)} cells across; "
          "Celik et al. 2008). Noise: the 95 % half-widths of two levels combined; the centreline values carry no interval "
          "(a point of the averaged field).", "",
          "| quantity | " + " | ".join(str(r["n"]) for r in ok) + " | observed order p | Richardson estimate | GCI (finest) |",
          "|:--|" + "--:|" * (len(ok) + 3)]
    rows = {}
    for name, f, e in quantities:
        res, why = observed_order(fine, f, e) if len(fine) == 3 else (None, "fewer than 3 levels")
        rows[name] = res
        vals = " | ".join(f"{f(r):.4g}" if f(r) == f(r) else "–" for r in ok)
        if res:
            # LBM is second order in space: an observed order outside 1-3, or a GCI above 20 %, means the
            # levels are not in the asymptotic range, and the extrapolation is not an error estimate
            far = " (not asymptotic: LBM is formally 2nd order)" if not (1.0 <= res[0] <= 3.0 and res[2] <= 0.2) else ""
            md.append(f"| {name} | {vals} | {res[0]:.2f}{far} | {res[1]:.4g} | {100 * res[2]:.1f} % |")
        else:
            md.append(f"| {name} | {vals} | – ({why}) | – | – |")
    return md, quantities


def decides(name):
    """The quantities the recommendation compares: what the particles do."""
    return name.startswith("particle") or name == "circulation rate"


def recommend(ok, quantities):
    """The cheapest level whose particle statistics lie within 3 % of the finest level's (or within the two levels'
    combined 95 % noise where that is wider): particles are what the flagship reports."""
    finest = ok[-1]
    picks = []
    skipped = [name for name, f, e in quantities if decides(name) and f(finest) != f(finest)]
    for r in ok:
        good = True
        for name, f, e in quantities:
            if not decides(name) or f(finest) != f(finest):
                continue   # not a particle statistic, or the finest level has no value to compare with
            noise = math.hypot(e(r), e(finest)) if e(r) == e(r) and e(finest) == e(finest) else 0.0
            if not abs(f(r) - f(finest)) <= max(0.03 * abs(f(finest)), noise):   # NaN (no value) is not close
                good = False
        if good:
            picks.append(r)
    # cheapest by the gas's cell updates: machine-independent (wall times move with the load), and
    # the push costs about the same at every level
    best = min(picks, key=lambda r: r["gas_updates"])
    return best, finest, skipped


def plot(ok, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import matplotlib.ticker
    except ImportError:
        print("matplotlib missing: no figure (apt-get install python3-matplotlib)")
        return
    n = [r["n"] for r in ok]
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    for z, col in zip(ZONES, ["C3", "C0", "C2", "C1"]):
        ax[0, 0].errorbar(n, [r["gas"][z] for r in ok], yerr=[r["gas_hw"][z] for r in ok], marker="o", color=col, label=z,
                          capsize=3)
    ax[0, 0].set_xlabel("lattice cells across the vessel")
    ax[0, 0].set_ylabel("zone gas u_z (m/s)")
    ax[0, 0].set_title("(a) the averaged gas per zone (95 % window interval)")
    ax[0, 0].legend(fontsize=8)
    for r in ok:
        ax[0, 1].plot(r["centre"], [1e3 * z for z in HEIGHTS], marker=".", label=f"{r['n']} across")
    ax[0, 1].set_xlabel("centreline gas u_z (m/s)")
    ax[0, 1].set_ylabel("height above the distributor (mm)")
    ax[0, 1].set_title("(b) the jet on the axis")
    ax[0, 1].legend(fontsize=8)
    ax[1, 0].errorbar(n, [r["tube"] for r in ok], yerr=[r["tube_hw"] for r in ok], marker="o", color="C3",
                      label="tube v_z", capsize=3)
    ax[1, 0].errorbar(n, [r["annulus"] for r in ok], yerr=[r["annulus_hw"] for r in ok], marker="s", color="C0",
                      label="annulus v_z", capsize=3)
    ax[1, 0].axhline(0, color="grey", lw=0.5)
    ax[1, 0].set_xlabel("lattice cells across the vessel")
    ax[1, 0].set_ylabel("particle v_z (m/s)")
    ax[1, 0].set_title("(c) what the particles do (95 % batch-means)")
    ax[1, 0].legend(fontsize=8)
    ax[1, 1].plot(n, [r["spinup_s"] for r in ok], marker="o", label="gas: spin-up + averaging (s)")
    ax[1, 1].plot(n, [r["push_wall"] for r in ok], marker="s", label="particles: push (s)")
    ax[1, 1].set_xscale("log")
    ax[1, 1].set_yscale("log")
    ax[1, 1].set_xticks(n)
    ax[1, 1].xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax[1, 1].xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax[1, 1].set_xlabel("lattice cells across the vessel")
    ax[1, 1].set_ylabel("wall-clock s")
    ax[1, 1].set_title("(d) cost")
    ax[1, 1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def write_section(md, path):
    text = open(path).read() if os.path.exists(path) else ""
    block = BEGIN + "\n" + "\n".join(md) + "\n" + END
    if BEGIN in text and END in text:
        text = text[:text.index(BEGIN)] + block + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--levels", default="16,20,24,32,40", help="lattice.cells_across values, comma-separated")
    ap.add_argument("--particles", type=int, default=50000)
    ap.add_argument("--time", type=float, default=15.0)
    ap.add_argument("--warmup", type=float, default=7.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--reuse", action="store_true", help="keep the runs already in --work")
    ap.add_argument("--no-write", action="store_true", help="print only: leave the tables' file and the figure alone")
    ap.add_argument("--note", default="", help="a sentence for the section's header (e.g. what else ran on the machine)")
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes", "wurster.toml"))
    ap.add_argument("--tradeoff", default=os.path.join(ROOT, "perf", "TRADEOFF.md"), help="the file the section goes into")
    ap.add_argument("--figure", default=os.path.join(ROOT, "perf", "lattice_resolution.png"))
    ap.add_argument("--cli", default=os.path.join(ROOT, "build/release/bin/spoutflow"))
    ap.add_argument("--work", default=os.path.join(tempfile.gettempdir(), "spoutflow-lattice-resolution"))
    args = ap.parse_args()
    args.work = os.path.abspath(args.work)
    args.scene = os.path.abspath(args.scene)
    try:
        levels = sorted({int(v) for v in args.levels.split(",")})
    except ValueError:
        sys.exit(f"--levels {args.levels}: expected integers separated by commas, e.g. 16,24,32,48")
    if len(levels) < 3:
        sys.exit(f"--levels {args.levels}: at least 3 levels (the observed order needs three)")
    if not os.access(args.cli, os.X_OK):
        sys.exit(f"{args.cli}: not found; build first (tools/setup.sh)")
    os.makedirs(args.work, exist_ok=True)
    t0 = time.time()
    results = []
    for n in levels:
        print(f"level {n} cells across ({time.time() - t0:.0f} s so far)", flush=True)
        results.append(level(args, n))
    ok = [r for r in results if "failed" not in r]
    failed = [r for r in results if "failed" in r]
    md = ["## Lattice resolution (lattice.cells_across)", "",
          f"Generated by `/usr/bin/python3 perf/lattice_resolution.py --levels {','.join(map(str, levels))} --particles "
          f"{args.particles} --time {args.time} --warmup {args.warmup} --threads {args.threads}"
          f"{' --reuse' if args.reuse else ''}` on "
          f"{time.strftime('%Y-%m-%d')} ({os.uname().nodename}, {os.cpu_count()} vCPU; {(time.time() - t0) / 60:.1f} min "
          f"of new runs). {os.path.relpath(args.scene, ROOT)} with only lattice.cells_across changed; each level's gas is spun up and averaged "
          f"to the scene's tolerance, then the particles run in it. Figure: {os.path.basename(args.figure)}."
          + (" " + args.note if args.note else ""), ""]
    for r in failed:
        md.append(f"- {r['n']} cells across **failed**: {r['failed']}")
    if failed:
        md.append("")
    if not ok:
        sys.exit("no level ran:\n" + "\n".join(md))
    md += tables(ok, args) + [""]
    conv, quantities = convergence(ok)
    md += conv + [""]
    best, finest, skipped = recommend(ok, quantities)
    rule = ("the cheapest level (fewest gas cell updates) whose particle tube and annulus v_z and circulation rate lie within 3 % of the finest "
            "level's, or within the two levels' combined 95 % noise where wider")
    if skipped:
        rule += f" ({', '.join(skipped)}: no value at the finest level, not compared)"
    if best is finest:
        md += [f"Recommendation ({rule}): no coarser level qualifies, so at these levels the particle statistics are "
               f"**not grid-converged**: use **{finest['n']} cells across** where they matter ({finest['spinup_s']:.0f} s "
               f"of gas, {finest['push_wall']:.0f} s of particles here), and read coarser results as trends. The finest "
               "level is the reference only because nothing finer ran; where the observed order is far from 2 or the "
               "Richardson estimate far from it, it carries an error of that size too."]
    else:
        md += [f"Recommendation ({rule}): **{best['n']} cells across** ({best['spinup_s']:.0f} s of gas, "
               f"{best['push_wall']:.0f} s of particles here, against {finest['spinup_s']:.0f} s and "
               f"{finest['push_wall']:.0f} s at {finest['n']}). The finest level is the reference only because nothing "
               "finer ran: where the Richardson estimate is far from it, the finest level carries that error too."]
    print("\n".join(md))
    if args.no_write:
        return
    write_section(md, args.tradeoff)
    plot(ok, args.figure)


if __name__ == "__main__":
    main()
