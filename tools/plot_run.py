#!/usr/bin/env python3
"""Plots of a spoutflow run: turns an output folder (summary.json and the CSV tables that
`spoutflow run` writes) into PNG files.

  python3 tools/plot_run.py OUTDIR [--out PLOTDIR] [--dpi N]     (OUTDIR of spoutflow run or sweep)

Writes into PLOTDIR (default OUTDIR/plots):
  vz_profiles.png          mean vertical velocity over height (draft tube, annulus) and over radius per height band
  vz_distributions.png     v_z histogram per zone
  cycle_time.png           completed-cycle time histogram, with their mean and median, the Little's-law mean
                           and the life-table median (open cycles included)
  residence_time.png       draft-tube residence time per pass
  impacts.png              impact angle and normal-speed histograms per wall
  impacts_by_zone.png      the same for the impacts that happened in each zone (zones.csv)
  concentration.png        time-averaged particle number per m^3 on the r-z grid
  snapshot_side_view.png   x-z side view of the last HDF5 snapshot (OUTDIR/snapshots/particles_NNNNNN.h5),
                           coloured by speed; skipped with a note when there is none

The sweep folder of `spoutflow sweep` (OUTDIR/sweep, with sweep.json) gives instead:
  sweep_vz.png             tube and annulus mean v_z with their 95 % intervals: lines over the swept key
                           (one key), heat maps over the two keys (two), per member (more)

Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib), and h5py
(python3-h5py) for the snapshot view only. Runs headless (Agg backend). When the python3 that
runs it lacks them (a pyenv or virtualenv python3 ahead of Debian's on PATH) and the system's
/usr/bin/python3 (or $SPOUTFLOW_PLOT_PYTHON) has them, it runs itself again with that one.
Exit codes: 0 done, 2 not a spoutflow output folder or bad arguments, 3 missing Python packages.
"""
import argparse
import csv
import glob
import json
import math
import os
import sys


def fail(msg, code=2):
    print(f"plot_run.py: {msg}", file=sys.stderr)
    sys.exit(code)


NEEDED = ("numpy", "matplotlib")   # without them nothing is plotted
WANTED = NEEDED + ("h5py",)         # h5py: the snapshot side view only
# The interpreter to run again with when this one lacks the modules: Debian's, where
# tools/bootstrap.sh installs python3-numpy, -matplotlib and -h5py (a pyenv or virtualenv
# python3 earlier on PATH does not see those).
SYSTEM_PYTHON = os.environ.get("SPOUTFLOW_PLOT_PYTHON", "/usr/bin/python3")
REEXEC_MARK = "SPOUTFLOW_PLOT_REEXEC"   # set for the second run, so that it never loops


def missing_modules(names):
    """The modules of `names` this interpreter cannot import (found, not imported: cheap)."""
    import importlib.util

    return [m for m in names if importlib.util.find_spec(m) is None]


def missing_in(python, names):
    """The modules of `names` that interpreter `python` lacks, or None when it does not run."""
    import subprocess

    probe = "import importlib.util, sys; print(' '.join(m for m in sys.argv[1:] if importlib.util.find_spec(m) is None))"
    try:
        r = subprocess.run([python, "-c", probe, *names], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.split() if r.returncode == 0 else None


def ensure_modules():
    """Runs the script again with SYSTEM_PYTHON when this interpreter lacks a module that one has;
    exits 3, naming each interpreter and what it lacks, when neither can plot."""
    here = missing_modules(WANTED)
    if not here:
        return
    lacking = [m for m in here if m in NEEDED]
    if os.environ.get(REEXEC_MARK):   # this is the second run: the probe said it had them
        fail(f"needs {', '.join(NEEDED)}: {os.environ[REEXEC_MARK]} has none of {', '.join(lacking)}, and {sys.executable} "
             f"found them when asked but cannot import them now (PYTHONPATH?)", code=3)
    there = missing_in(SYSTEM_PYTHON, WANTED)
    # Run again where that gains something: all the needed modules, and what this one lacks.
    if there is not None and not any(m in there for m in NEEDED) and (lacking or not there):
        print(f"plot_run.py: note: {sys.executable} has no {', '.join(here)}; running with {SYSTEM_PYTHON}, which has "
              f"{'them' if not there else ', '.join(NEEDED)}", file=sys.stderr)
        sys.stderr.flush()
        os.environ[REEXEC_MARK] = sys.executable
        os.execv(SYSTEM_PYTHON, [SYSTEM_PYTHON, os.path.abspath(__file__), *sys.argv[1:]])
    if not lacking:
        return   # h5py alone: the side view is skipped with a note
    pip = f"{sys.executable} -m pip install {' '.join(here)}"
    if there is None:
        fail(f"needs {', '.join(NEEDED)}: {sys.executable} has no {', '.join(lacking)}, and there is no {SYSTEM_PYTHON} "
             f"to run it with; install them for this interpreter ({pip}), or run the script with a python3 that has "
             f"them (SPOUTFLOW_PLOT_PYTHON=/path/to/python3 names one to try)", code=3)
    # Debian's packages install into /usr/bin/python3 only: advise them for that one, and only
    # those it lacks (the probe just said so).
    debian = {"numpy": "python3-numpy", "matplotlib": "python3-matplotlib", "h5py": "python3-h5py"}
    there_install = (f"apt-get install {' '.join(debian[m] for m in there)}" if SYSTEM_PYTHON == "/usr/bin/python3"
                     else f"{SYSTEM_PYTHON} -m pip install {' '.join(there)}")
    fail(f"needs {', '.join(NEEDED)}: {sys.executable} has no {', '.join(lacking)}, and {SYSTEM_PYTHON} has no "
         f"{', '.join(there)} either; install them there ({there_install}) and run `{SYSTEM_PYTHON} {sys.argv[0]} ...`, "
         f"or install them for this interpreter ({pip})", code=3)


def read_csv(path):
    """Rows of a CSV file as a list of dicts; numbers converted to float where they parse."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = []
    for r in rows:
        d = {}
        for k, v in r.items():
            try:
                d[k] = float(v)
            except (TypeError, ValueError):
                d[k] = v
        out.append(d)
    return out


def column(rows, name):
    return [r[name] for r in rows]


def as_number(text):
    try:
        return float(text)
    except ValueError:
        return None


def plot_sweep(sweep, plt, np, save, source):
    """sweep_vz.png from sweep.json: what each member's keys did to the tube and annulus v_z."""
    keys, members = sweep.get("keys", []), sweep.get("members", [])
    if not keys or not members:
        fail(f"{source}: no keys or members")
    zones = (("draft_tube", "draft tube"), ("annulus", "annulus"))

    def vz(m, zone):
        z = m["zones"][zone]
        return z["mean_vz"], (z["mean_vz_ci95"] or 0.0)

    if len(keys) == 2:
        xs = list(dict.fromkeys(m["set"][keys[1]] for m in members))   # columns: the fastest key
        ys = list(dict.fromkeys(m["set"][keys[0]] for m in members))
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
        for ax, (zone, label) in zip(axes, zones):
            grid = np.full((len(ys), len(xs)), np.nan)
            ci = np.full_like(grid, np.nan)
            for m in members:
                grid[ys.index(m["set"][keys[0]]), xs.index(m["set"][keys[1]])], \
                    ci[ys.index(m["set"][keys[0]]), xs.index(m["set"][keys[1]])] = vz(m, zone)
            im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
            for (i, j), v in np.ndenumerate(grid):
                if np.isfinite(v):
                    ax.text(j, i, f"{v:+.3f}\n\u00b1{ci[i, j]:.3f}", ha="center", va="center", color="w", fontsize=8)
            ax.set_xticks(range(len(xs)), xs)
            ax.set_yticks(range(len(ys)), ys)
            ax.set_xlabel(keys[1])
            ax.set_ylabel(keys[0])
            ax.set_title(f"{label}: mean v_z (m/s)")
            fig.colorbar(im, ax=ax)
    else:
        fig, ax = plt.subplots(figsize=(8, 4.8))
        one = len(keys) == 1
        labels = [m["set"][keys[0]] if one else str(m["member"]) for m in members]
        nums = [as_number(v) for v in labels]
        x = nums if one and all(v is not None for v in nums) else list(range(len(members)))
        for zone, label in zones:
            means, errs = zip(*(vz(m, zone) for m in members))
            ax.errorbar(x, means, yerr=errs, marker="o", capsize=3, label=label)
        if x is not nums:
            ax.set_xticks(x, labels)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel(keys[0] if one else "member (" + ", ".join(keys) + ": sweep.csv)")
        ax.set_ylabel("mean v_z (m/s), 95 % interval")
        ax.legend()
    fig.suptitle(f"spoutflow sweep: {len(members)} members")
    fig.tight_layout()
    save(fig, "sweep_vz.png")


def plot_modules():
    """numpy and pyplot on the Agg backend (no display needed), or exit 3 with the reason."""
    try:
        import numpy as np
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:   # found by ensure_modules but broken (another numpy's build, for one)
        fail(f"needs numpy and matplotlib ({e}; this is {sys.executable})", code=3)
    return np, plt


def png_writer(plt, args, written):
    """save(fig, name): the figure as a PNG in --out (default OUTDIR/plots), its path added to `written`."""
    plotdir = args.out or os.path.join(args.outdir, "plots")
    os.makedirs(plotdir, exist_ok=True)

    def save(fig, name):
        path = os.path.join(plotdir, name)
        fig.savefig(path, dpi=args.dpi)
        plt.close(fig)
        written.append(path)

    return save


def plot_sweep_folder(sweep_path, args):
    try:
        with open(sweep_path) as f:
            sweep = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{sweep_path}: not readable as JSON ({e})")
    np, plt = plot_modules()
    written = []
    save = png_writer(plt, args, written)
    plot_sweep(sweep, plt, np, save, sweep_path)
    for w in written:
        print(w)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="plot_run.py",
        description="Turn a spoutflow output folder (summary.json + CSV tables) into PNG plots: v_z profiles, "
        "v_z distributions, cycle- and residence-time histograms, per-wall impact histograms, the r-z "
        "concentration map and, when an HDF5 snapshot exists, an x-z side view of the particles.",
        epilog="Example: python3 tools/plot_run.py spoutflow-out/wurster   (PNGs go to spoutflow-out/wurster/plots)",
    )
    ap.add_argument("outdir", metavar="OUTDIR", help="output folder of `spoutflow run` (has summary.json)")
    ap.add_argument("--out", metavar="PLOTDIR", help="folder for the PNGs (default: OUTDIR/plots)")
    ap.add_argument("--dpi", type=int, default=110, help="resolution of the PNGs (default: 110)")
    args = ap.parse_args(argv)
    if argv is None:   # run as a program (not imported and called): make sure it can plot
        ensure_modules()

    outdir = args.outdir
    summary_path = os.path.join(outdir, "summary.json")
    if not os.path.isdir(outdir):
        fail(f"{outdir}: no such folder")
    sweep_path = os.path.join(outdir, "sweep.json")
    if os.path.isfile(sweep_path) and not os.path.isfile(summary_path):
        return plot_sweep_folder(sweep_path, args)
    if not os.path.isfile(summary_path):
        fail(f"{outdir}: not a spoutflow output folder (no summary.json; run `spoutflow run SCENE --out {outdir}` first)")
    try:
        with open(summary_path) as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{summary_path}: not readable as JSON ({e})")
    if not isinstance(summary, dict) or "spoutflow_version" not in summary:
        fail(f"{summary_path}: not a spoutflow summary (no spoutflow_version)")

    np, plt = plot_modules()
    from matplotlib.colors import LogNorm

    written = []
    save = png_writer(plt, args, written)
    title = f"{summary.get('scene', '?')}  ({summary.get('particles', '?')} particles, " \
            f"{summary.get('simulated_time_s', 0):.3g} s)"

    def table(name):
        path = os.path.join(outdir, name)
        return read_csv(path) if os.path.isfile(path) else None

    # v_z profiles over height and radius
    hp, rp = table("profile_height.csv"), table("profile_radius.csv")
    if hp and rp:
        fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
        zc = [0.5 * (r["z_lo_m"] + r["z_hi_m"]) for r in hp]
        for zone, col in (("tube", "C3"), ("annulus", "C0")):
            v = [r[f"{zone}_vz_mean_m_per_s"] if r[f"{zone}_count"] > 0 else math.nan for r in hp]
            ax[0].plot(v, zc, "o-", color=col, ms=3, label="draft tube" if zone == "tube" else "annulus")
        ax[0].axvline(0, color="k", lw=0.5)
        ax[0].set_xlabel("mean $v_z$ (m/s)")
        ax[0].set_ylabel("height z (m)")
        ax[0].set_title("vertical velocity over height")
        ax[0].legend()
        for band in sorted({int(r["band"]) for r in rp}):
            rows = [r for r in rp if int(r["band"]) == band]
            rc = [0.5 * (r["r_lo_m"] + r["r_hi_m"]) * 1e3 for r in rows]
            v = [r["vz_mean_m_per_s"] if r["count"] > 0 else math.nan for r in rows]
            ax[1].plot(rc, v, "o-", ms=3, label=f"z {rows[0]['z_lo_m']:.3f}-{rows[0]['z_hi_m']:.3f} m")
        ax[1].axhline(0, color="k", lw=0.5)
        ax[1].set_xlabel("radius r (mm)")
        ax[1].set_ylabel("mean $v_z$ (m/s)")
        ax[1].set_title("vertical velocity over radius (height bands)")
        ax[1].legend(fontsize=8)
        fig.suptitle(title, fontsize=9)
        fig.tight_layout()
        save(fig, "vz_profiles.png")
    else:
        print("plot_run.py: note: no profile tables (statistics.profiles = \"off\"?): vz_profiles.png skipped")

    # v_z distributions per zone
    vh = table("vz_histogram.csv")
    if vh:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        lo = np.array(column(vh, "vz_lo_m_per_s"))
        hi = np.array(column(vh, "vz_hi_m_per_s"))
        inner = np.isfinite(lo) & np.isfinite(hi)
        centre = 0.5 * (lo[inner] + hi[inner])
        width = hi[inner] - lo[inner]
        for zone in ("draft_tube", "annulus", "gap", "fountain"):
            n = np.array(column(vh, f"{zone}_count"))[inner]
            if n.sum() > 0:
                ax.plot(centre, n / (n.sum() * width), label=zone.replace("_", " "), lw=1)
        ax.set_xlabel("$v_z$ (m/s)")
        ax.set_ylabel("probability density (s/m)")
        ax.set_title("vertical particle velocity per zone")
        ax.legend()
        fig.suptitle(title, fontsize=9)
        fig.tight_layout()
        save(fig, "vz_distributions.png")

    # cycle and residence time histograms
    circ = summary.get("circulation", {})
    for name, key, label in (("cycle_time", "cycle_time", "cycle (circulation) time"),
                             ("residence_time", "residence_time_tube", "residence time per pass in the draft tube")):
        rows = table(f"{name}.csv")
        if not rows:
            print(f"plot_run.py: note: no {name}.csv (statistics.tracking = \"off\"?): {name}.png skipped")
            continue
        lo = np.array(column(rows, f"{name}_lo_s"))
        hi = np.array(column(rows, f"{name}_hi_s"))
        n = np.array(column(rows, "count"))
        w = lo[1] - lo[0] if len(lo) > 1 else 1.0
        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.bar(lo, n, width=w, align="edge", color="C2", edgecolor="none")
        info = circ.get(key, {})
        done = "completed " if key == "cycle_time" else ""
        if info.get("count", 0) > 0:
            ax.axvline(info["mean_s"], color="k", ls="--", label=f"{done}mean {info['mean_s']:.3g} s")
            ax.axvline(info["median_s"], color="C3", ls=":",
                       label=f"{done}median {'> ' if info.get('median_open') else ''}{info['median_s']:.3g} s")
        every = circ.get("cycle_time_all", {}) if key == "cycle_time" else {}
        if every.get("little_mean_s", 0) > 0:   # the unbiased cycle time (open cycles included)
            ax.axvline(every["little_mean_s"], color="C0", ls="-", label=f"Little's-law mean {every['little_mean_s']:.3g} s")
            med = every["km_median_s"]
            ax.axvline(med, color="C1", ls="-.",
                       label=f"life-table median {'> ' if every.get('km_median_open') else ''}{med:.3g} s")
        if ax.get_legend_handles_labels()[0]:
            ax.legend()
        if n[-1] > 0:
            ax.text(0.98, 0.95, f"{int(n[-1])} above {lo[-1]:.3g} s", transform=ax.transAxes, ha="right", va="top")
        ax.set_xlabel(f"{label} (s)")
        ax.set_ylabel("count")
        ax.set_title(f"{label}: {int(n.sum())} events")
        if n.sum() == 0:
            ax.text(0.5, 0.5, "none completed in this run", transform=ax.transAxes, ha="center")
        fig.suptitle(title, fontsize=9)
        fig.tight_layout()
        save(fig, f"{name}.png")

    # impact histograms per wall, and per zone (the impacts that happened in it, on any wall)
    def impact_histograms(rows, label, name):
        shown = [r for r in rows if r["impacts"] > 0] or rows
        fig, ax = plt.subplots(2, len(shown), figsize=(3.2 * len(shown), 6), squeeze=False)
        angle_cols = [k for k in rows[0] if k.startswith("angle_") and k.endswith("_deg")]
        speed_cols = [k for k in rows[0] if k.startswith("speed_") and k.endswith("_m_per_s")]
        a_lo = [float(k.split("_")[1]) for k in angle_cols]
        s_lo = [float(k.split("_")[1]) for k in speed_cols]
        for j, r in enumerate(shown):
            ax[0][j].bar(a_lo, [r[k] for k in angle_cols], width=a_lo[1] - a_lo[0], align="edge", color="C1")
            ax[0][j].set_title(f"{label(r)}: {int(r['impacts'])}", fontsize=9)
            ax[0][j].set_xlabel("impact angle (deg)")
            ax[1][j].bar(s_lo, [r[k] for k in speed_cols], width=s_lo[1] - s_lo[0], align="edge", color="C4")
            ax[1][j].set_xlabel("normal impact speed (m/s)")
        ax[0][0].set_ylabel("impacts")
        ax[1][0].set_ylabel("impacts")
        fig.suptitle(title + "  (last speed bin open-ended)", fontsize=9)
        fig.tight_layout()
        save(fig, name)

    imp = table("impacts.csv")
    if imp:
        impact_histograms(imp, lambda r: f"{r['wall']} ({r['model']})", "impacts.png")
    zones = table("zones.csv")
    if zones and "angle_0_5_deg" in zones[0]:
        impact_histograms(zones, lambda r: f"in the {r['zone']}", "impacts_by_zone.png")

    # r-z concentration map
    cm = table("concentration.csv")
    if cm:
        r_edges = sorted({r["r_lo_m"] for r in cm} | {r["r_hi_m"] for r in cm})
        z_edges = sorted({r["z_lo_m"] for r in cm} | {r["z_hi_m"] for r in cm})
        nr, nz = len(r_edges) - 1, len(z_edges) - 1
        grid = np.array(column(cm, "particles_per_m3")).reshape(nr, nz).T   # rows r-major in the table
        fig, ax = plt.subplots(figsize=(5, 8))
        positive = grid[grid > 0]
        norm = LogNorm(vmin=positive.min(), vmax=positive.max()) if positive.size else None
        mesh = ax.pcolormesh(np.array(r_edges) * 1e3, np.array(z_edges), np.ma.masked_less_equal(grid, 0), norm=norm,
                             cmap="viridis", shading="flat")
        fig.colorbar(mesh, ax=ax, label="particles per m$^3$ (time average)")
        ax.set_xlabel("radius r (mm)")
        ax.set_ylabel("height z (m)")
        ax.set_title("particle concentration (r-z)")
        fig.suptitle(title, fontsize=8)
        fig.tight_layout()
        save(fig, "concentration.png")
    else:
        print("plot_run.py: note: no concentration.csv: concentration.png skipped")

    # side view of the last snapshot
    snaps = sorted(glob.glob(os.path.join(outdir, "snapshots", "particles_[0-9][0-9][0-9][0-9][0-9][0-9].h5")))
    if not snaps:
        print(f"plot_run.py: note: no HDF5 snapshot in {os.path.join(outdir, 'snapshots')}: side view skipped")
    else:
        try:
            import h5py
        except ImportError:
            print("plot_run.py: note: h5py is not installed (python3-h5py): side view skipped")
            h5py = None
        if h5py is not None:
            path = snaps[-1]
            with h5py.File(path, "r") as f:
                p = f["particles"]
                x, z = np.asarray(p["x"]), np.asarray(p["z"])
                speed = np.sqrt(np.asarray(p["vx"]) ** 2 + np.asarray(p["vy"]) ** 2 + np.asarray(p["vz"]) ** 2)
                t = float(f.attrs.get("time", float("nan")))
            fig, ax = plt.subplots(figsize=(5, 8))
            sc = ax.scatter(x * 1e3, z, c=speed, s=1.0, cmap="plasma", linewidths=0)
            fig.colorbar(sc, ax=ax, label="speed (m/s)")
            ax.set_xlabel("x (mm)")
            ax.set_ylabel("z (m)")
            ax.set_aspect("auto")
            ax.set_title(f"side view, t = {t:.4g} s ({os.path.basename(path)}, {x.size} particles)", fontsize=8)
            fig.tight_layout()
            save(fig, "snapshot_side_view.png")

    for w in written:
        print(w)
    return 0


if __name__ == "__main__":
    sys.exit(main())
