#!/usr/bin/python3
"""Wall-model study: how the description of wall impacts changes the particle velocities in the
draft tube and in the annulus of the Wurster bed. Runs the spoutflow CLI and turns its output
folders into figures and a Markdown table of results.

Usage (Debian's python3 with numpy and matplotlib; headless, Agg backend):

  /usr/bin/python3 studies/wall_models/run_study.py run    --cli PATH [--scene SCENE] --out OUT
                                                   [-n N] [--time T] [--warmup W] [--threads K] [--force]
  /usr/bin/python3 studies/wall_models/run_study.py report --out OUT [--figures FIGDIR] [--results FILE.md]
  /usr/bin/python3 studies/wall_models/run_study.py all    (the options of both: run, then report)

Defaults: scene scenes/wurster.toml (of this repository), n 20000, time 8 s, warm-up 4 s,
threads os.cpu_count(), figures OUT/figures, results OUT/results.md.

`run` does, in this order (a step whose outputs exist is skipped unless --force):
  (a) OUT/grid     `sweep` of the fixed-coefficient model over walls.default.e_n x e_t in
                   {0.5, 0.7, 0.9}^2 (9 members; the distributor keeps its own coefficients);
  (b) OUT/models   `compare` of every wall-model preset (fixed first), reading the gas field the
                   grid's member_0 solved when there is one (lattice scenes), so it is not solved again;
  (c) OUT/sens     one-at-a-time sensitivities: for each wall of tube_inner, tube_outer, vessel,
                   distributor and each of e_n, e_t, one `run` of the fixed model with that
                   coefficient 0.2 below what the fixed compare run applied there (its
                   summary.json; the scene's value for a wall without impacts), same seed,
                   options and gas field, every wall set to the plain fixed model as compare's
                   `fixed` preset does, into OUT/sens/<wall>.<coef>. (With nothing lowered such a
                   run reproduces models/fixed bit for bit: the pairing is exact.)
Analytic-gas scenes have no gas field to share; lattice scenes solve it once, in (a).
Each step's CLI output goes to OUT/logs/<step>.log. OUT/study.json records the options; a second
`run` with other options into the same OUT is refused unless --force.

`report` writes into FIGDIR (PNG, 110 dpi):
  models_vz.png            per model and per grid member: tube and annulus mean v_z, 95 % interval, median
  grid_vz.png              heat maps over e_n x e_t of tube and annulus mean v_z (mean +- 95 %)
  profiles_height.png      v_z over height in the tube and in the annulus, one line per model
  profiles_radius.png      v_z over radius, one panel per height band, one line per model
  impacts.png              impact-angle and normal-speed distributions of the impacts in the draft tube,
                           the annulus and the gap (where the distributor's are), one line per model
  restitution_applied.png  mean e_n and e_t applied at impacts in the tube and in the annulus, per model
  sensitivities.png        d(mean v_z)/d(coefficient) per wall and coefficient, tube and annulus, 95 %
and the Markdown tables (printed to stdout too): per model, per grid member, the sensitivities,
and a check of this script's paired differences against compare.csv's.

Paired differences (sensitivities, check): computed here from the two runs' timeseries.csv rows
that start at or after the warm-up, by paired batch means (see paired_difference()).

How long: 9 + 7 + 8 = 24 runs of N particles over T s (dt 0.5 ms) and, for a lattice scene, one
spin-up. At the defaults on the flagship: 1880 s on 2 vCPUs with 2 threads (machine A,
2026-12-17: the grid 657 s with the 84 s spin-up, the models 698 s, hard-sphere 241 s of it, the
sensitivities 525 s). The tiny check (analytic scene, -n 300 --time 1.5 --warmup 0.75
--threads 1) takes about 10 s for `run` and 5-10 s for `report`.

Exit codes: 0 done, 2 a missing folder or file, bad options or a failed CLI run.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

REPO = Path(__file__).resolve().parents[2]
GRID_VALUES = "0.5,0.7,0.9"
SENS_WALLS = ("tube_inner", "tube_outer", "vessel", "distributor")
SENS_COEFS = ("e_n", "e_t")
SENS_STEP = -0.2                    # the coefficient change of a sensitivity run
ZONES = ("draft_tube", "annulus")   # the two zones the study is about
ZONE_LABEL = {"draft_tube": "draft tube", "annulus": "annulus"}
DPI = 110
# Two-sided 95 % quantiles of Student's t, df = 1..30: at most 30 batches, so no more is needed.
T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
        2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
        2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042)


class StudyError(Exception):
    """A condition the user can fix (a missing folder, a failed run): reported without a traceback."""


# ---------------------------------------------------------------------------------------------
# Statistics: paired batch means on two runs' time series, independent of the C++ code

def t975(df):
    """Student's t two-sided 95 % quantile for df degrees of freedom (1 <= df <= 30)."""
    if df < 1:
        return math.inf
    return T975[min(df, 30) - 1]


def read_table(path):
    """A CSV file as {column: numpy array of floats}; empty cells read as NaN."""
    path = Path(path)
    if not path.is_file():
        raise StudyError(f"missing file {path}")
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise StudyError(f"{path} has no rows")
    def num(v):
        try:
            return float(v)
        except (TypeError, ValueError):
            return math.nan
    return {k: np.array([num(r[k]) for r in rows]) for k in rows[0]}


def zone_weights(ts, zone, warmup):
    """Per measured row of a timeseries table: (weight, weight * mean v_z) of `zone`, and t_start.

    The weight share * samples is proportional to the zone's particle-samples in the row, so
    that sums over rows give the particle-sample mean (a ratio of sums), not a mean of row means."""
    # A row that straddles the warm-up is not measured; the tolerance absorbs the CSV's rounding.
    keep = ts["t_start_s"] >= warmup - 1e-9 * max(1.0, warmup)
    w = ts[f"{zone}_share"][keep] * ts["samples"][keep]
    return w, w * ts[f"{zone}_mean_vz_m_per_s"][keep], ts["t_start_s"][keep]


def ratio_mean(w, wv, lo, hi):
    """Ratio-of-sums mean over rows [lo, hi); NaN for an empty zone (no sample to average)."""
    den = w[lo:hi].sum()
    return wv[lo:hi].sum() / den if den > 0 else math.nan


def batch_stats(values):
    """Mean, 95 % half-width and lag-1 autocorrelation of batch values (t with b - 1 df)."""
    b = len(values)
    mean = float(np.mean(values))
    dev = values - mean
    ss = float(np.sum(dev * dev))
    lag1 = float(np.sum(dev[:-1] * dev[1:]) / ss) if ss > 0 else 0.0
    half = t975(b - 1) * math.sqrt(ss / (b - 1)) / math.sqrt(b)
    return mean, half, lag1


def paired_difference(ts_a, ts_b, zone, warmup, max_batches=30, min_batches=10):
    """Zone mean v_z of run B minus run A with a 95 % interval, by paired batch means.

    Both runs share the scene, the seed and so the rows; pairing them batch by batch removes the
    variation they share (the same injection, the same start-up), which an interval for
    independent runs would count twice. b = min(30, rows) equal batches taken from the end (the
    transient's end of the window is the one to drop); batch value = B's ratio-of-sums mean minus
    A's over the batch's rows. Batch values still correlated at lag 1 (> 1.645/sqrt(b), one-sided 5 %) make the
    interval too narrow: b is halved, down to no fewer than min_batches, and the result is marked
    correlated when it is still so there. Returns a dict: mean, ci95, batches, lag1, correlated,
    significant, valid (False when the runs' rows differ or are too few)."""
    wa, va, ta = zone_weights(ts_a, zone, warmup)
    wb, vb, tb = zone_weights(ts_b, zone, warmup)
    bad = dict(mean=math.nan, ci95=math.nan, batches=0, lag1=math.nan, correlated=False,
               significant=False, valid=False)
    # Pairing is only meaningful row against row over the same times.
    if len(ta) != len(tb) or len(ta) < min_batches or np.max(np.abs(ta - tb)) > 1e-6:
        return bad
    n = len(ta)
    b = min(max_batches, n)
    while True:
        m = n // b
        start = n - m * b
        vals = np.array([ratio_mean(wb, vb, lo, lo + m) - ratio_mean(wa, va, lo, lo + m)
                         for lo in range(start, n, m)])
        if not np.all(np.isfinite(vals)):
            return bad
        mean, half, lag1 = batch_stats(vals)
        correlated = lag1 > 1.645 / math.sqrt(b)
        if not correlated or b // 2 < min_batches:
            break
        b //= 2
    return dict(mean=mean, ci95=half, batches=b, lag1=lag1, correlated=correlated,
                significant=abs(mean) > half, valid=True)


# ---------------------------------------------------------------------------------------------
# Running the CLI

def load_json(path):
    """A JSON file, or a StudyError naming the missing file (a step not yet run)."""
    path = Path(path)
    if not path.is_file():
        raise StudyError(f"missing file {path}")
    with path.open() as f:
        return json.load(f)


def run_options(args):
    """The CLI options every run of the study gets, so that all of them are comparable."""
    return ["-n", str(args.n), "--time", repr(args.time), "--warmup", repr(args.warmup),
            "--threads", str(args.threads), "-q", "--snapshots", "0"]


def run_cli(cmd, log):
    """Run one CLI command, its output into `log`; a failure is reported with the log's tail."""
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("w") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)
    if rc != 0:
        tail = "".join(log.read_text().splitlines(keepends=True)[-15:])
        raise StudyError(f"{cmd[0]} {cmd[1]} failed (exit {rc}); last lines of {log}:\n{tail}")


def gas_field(out):
    """The gas field the grid's first member solved, or None (analytic gas: no such file)."""
    sweep = out / "grid" / "sweep" / "sweep.json"
    folder = load_json(sweep)["members"][0]["folder"] if sweep.is_file() else "member_0"
    path = out / "grid" / "sweep" / folder / "gas_field.h5"
    return path if path.is_file() else None


def field_settings(out):
    """--set for reading the shared gas field: solving a lattice gas again costs a spin-up per run."""
    path = gas_field(out)
    return ["--set", f"lattice.field_file={path}"] if path else []


def timed(name, todo, action):
    """Run a step unless `todo` is False, printing its progress and elapsed time."""
    if not todo:
        print(f"[{name}] outputs exist, skipped (--force runs it again)", flush=True)
        return
    print(f"[{name}] running ...", flush=True)
    t0 = time.monotonic()
    action()
    print(f"[{name}] done in {time.monotonic() - t0:.1f} s", flush=True)


def step_grid(args, out):
    """(a) the 3 x 3 fixed-coefficient grid: the baseline the models are measured against."""
    cmd = [args.cli, "sweep", args.scene, *run_options(args),
           "--set", f"walls.default.e_n={GRID_VALUES}", "--set", f"walls.default.e_t={GRID_VALUES}",
           "--out", str(out / "grid")]
    timed("grid", args.force or not (out / "grid/sweep/sweep.json").is_file(),
          lambda: run_cli(cmd, out / "logs/grid.log"))


def step_models(args, out):
    """(b) every wall-model preset on the same scene and seed (compare pairs them with fixed)."""
    cmd = [args.cli, "compare", args.scene, *run_options(args), *field_settings(out),
           "--out", str(out / "models")]
    timed("models", args.force or not (out / "models/compare.csv").is_file(),
          lambda: run_cli(cmd, out / "logs/models.log"))


def fixed_settings(fixed):
    """--set making every wall plain fixed, as compare's `fixed` preset does (rough walls off)."""
    s = []
    for wall in fixed["walls"]:
        s += ["--set", f"walls.{wall}.model=fixed", "--set", f"walls.{wall}.roughness=none"]
    return s


def merge(base, top):
    """Nested tables of `top` over those of `base`, key by key, as a scene's `extends` does."""
    out = dict(base)
    for k, v in top.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def scene_toml(path):
    """A scene file with the files it extends merged under it (tomllib, Python 3.11)."""
    try:
        import tomllib
        with open(path, "rb") as f:
            d = tomllib.load(f)
    except (ImportError, OSError, ValueError) as e:
        raise StudyError(f"cannot read the scene {path}: {e}")
    base = scene_toml(Path(path).parent / d.pop("extends")) if "extends" in d else {}
    return merge(base, d)


def fixed_applied(fixed, wall, coef):
    """What the fixed run applied at a wall, and whether it is measured (impacts) or the scene's.

    A wall without impacts has no mean coefficient (the summary says 0): the scene file's value
    (the wall's own, else walls.default) is then what the run would have applied."""
    w = fixed["walls"].get(wall, {})
    if w.get("impacts"):
        return w[f"mean_{coef}"], True
    walls = scene_toml(fixed["scene"]).get("walls", {})
    value = walls.get(wall, {}).get(coef, walls.get("default", {}).get(coef))
    if value is None:
        raise StudyError(f"wall {wall}: no impacts in models/fixed and no {coef} in the scene; "
                         "run longer or with more particles")
    return float(value), False


def sens_value(fixed, wall, coef):
    """The lowered coefficient of a sensitivity run, from what the fixed run applied at the wall."""
    return round(fixed_applied(fixed, wall, coef)[0] + SENS_STEP, 6)


def step_sens(args, out):
    """(c) one-at-a-time sensitivities: one coefficient of one wall lowered, all else as fixed."""
    fixed = load_json(out / "models/fixed/summary.json")
    jobs = [(w, c) for w in SENS_WALLS for c in SENS_COEFS]
    todo = [j for j in jobs if args.force or not (out / f"sens/{j[0]}.{j[1]}/summary.json").is_file()]
    def action():
        for k, (wall, coef) in enumerate(todo, 1):
            value = sens_value(fixed, wall, coef)
            cmd = [args.cli, "run", args.scene, *run_options(args), "--seed", str(fixed["seed"]),
                   *fixed_settings(fixed), *field_settings(out), "--set", f"walls.{wall}.{coef}={value}",
                   "--out", str(out / f"sens/{wall}.{coef}")]
            t0 = time.monotonic()
            run_cli(cmd, out / f"logs/sens_{wall}.{coef}.log")
            print(f"  [sens {k}/{len(todo)}] {wall}.{coef} = {value}: {time.monotonic() - t0:.1f} s", flush=True)
    timed("sens", bool(todo), action)


def check_options(args, out):
    """Refuse to mix runs of other options into one study (their differences would mean nothing)."""
    mine = dict(scene=args.scene, n=args.n, time=args.time, warmup=args.warmup)
    path = out / "study.json"
    # Only outputs make a mismatch matter: a run refused before its first step left none.
    done = any((out / d).exists() for d in ("grid", "models", "sens"))
    if path.is_file() and done and not args.force:
        old = load_json(path)
        if {k: old.get(k) for k in mine} != mine:
            raise StudyError(f"{out} holds a study run with other options ({path}: {old}); "
                             "use --force to run it again, or another --out")
    out.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(dict(mine, cli=args.cli), indent=1) + "\n")


def do_run(args):
    """The three steps in order: (b) reads (a)'s gas field, (c) reads (b)'s applied coefficients."""
    if not args.cli or not os.access(args.cli, os.X_OK):
        raise StudyError(f"--cli {args.cli!r}: not an executable spoutflow binary")
    if not Path(args.scene).is_file():
        raise StudyError(f"--scene {args.scene}: no such file")
    args.scene = str(Path(args.scene).resolve())
    out = Path(args.out).resolve()
    check_options(args, out)
    t0 = time.monotonic()
    step_grid(args, out)
    step_models(args, out)
    step_sens(args, out)
    print(f"run: all steps done in {time.monotonic() - t0:.1f} s ({out})", flush=True)


# ---------------------------------------------------------------------------------------------
# Loading the study's outputs

def need_dir(path, what):
    """A folder the report needs, or a StudyError saying which step makes it."""
    if not path.is_dir():
        raise StudyError(f"missing folder {path} ({what}); run `run_study.py run` first")
    return path


def load_study(out):
    """Everything the report reads: the grid, the models (compare order) and the sensitivity runs."""
    need_dir(out, "the study's output folder")
    grid = load_json(need_dir(out / "grid/sweep", "step (a), the grid sweep") / "sweep.json")
    models_dir = need_dir(out / "models", "step (b), compare")
    compare = read_rows(models_dir / "compare.csv")
    models = {}
    for row in compare:
        d = need_dir(models_dir / row["wall_model"], "a model of compare")
        models[row["wall_model"]] = dict(dir=d, summary=load_json(d / "summary.json"), compare=row)
    sens_dir = need_dir(out / "sens", "step (c), the sensitivity runs")
    sens = {}
    for wall in SENS_WALLS:
        for coef in SENS_COEFS:
            d = need_dir(sens_dir / f"{wall}.{coef}", "a sensitivity run")
            sens[(wall, coef)] = dict(dir=d, summary=load_json(d / "summary.json"))
    return dict(grid=grid, models=models, sens=sens)


def read_rows(path):
    """A CSV file as a list of dicts of strings (compare.csv keeps its empty reference cells)."""
    if not path.is_file():
        raise StudyError(f"missing file {path}")
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


# ---------------------------------------------------------------------------------------------
# Tables

def pm(mean, ci, digits=3):
    """mean +- ci, with n/a for a value the runs could not give."""
    if mean is None or not np.isfinite(mean):
        return "n/a"
    if ci is None or not np.isfinite(ci):
        return f"{mean:+.{digits}f}"
    return f"{mean:+.{digits}f} ± {ci:.{digits}f}"


def fnum(text):
    """A CSV cell as float; empty cells (the reference row) as NaN."""
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def verdict(significant, correlated):
    """Significance in words; correlated batch means make the verdict untrustworthy."""
    s = "yes" if significant else "no"
    return s + " (corr.)" if correlated else s


def md_table(header, rows):
    """A Markdown table (also readable as plain text on stdout)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def circulation(summary):
    """Circulation rate through the tube and its 95 % interval, particles/s."""
    c = summary["circulation"]["circulation_rate_particles_per_s"]
    s = summary.get("steady_state", {}).get("series", {}).get("circulation_rate", {})
    return c, s.get("half_width_95", math.nan)


def table_models(study):
    """(i) per model: zone means, medians, shares, circulation, and compare.csv's paired difference."""
    header = ["model"]
    for z in ("tube", "annulus"):
        header += [f"{z} mean v_z ± 95 % (m/s)", f"{z} median", f"{z} share"]
    header += ["circulation (1/s)", "Δ tube vs fixed ± 95 %", "sig.", "Δ annulus vs fixed ± 95 %", "sig."]
    rows = []
    for name, m in study["models"].items():
        c, zs = m["compare"], m["summary"]["zones"]
        row = [name]
        for z, key in (("tube", "draft_tube"), ("annulus", "annulus")):
            row += [pm(fnum(c[f"{z}_mean_vz_m_per_s"]), fnum(c[f"{z}_mean_vz_ci95_m_per_s"])),
                    f"{fnum(c[f'{z}_median_vz_m_per_s']):+.3f}", f"{100 * zs[key]['fraction']:.1f} %"]
        row.append(pm(*circulation(m["summary"]), digits=1).lstrip("+"))
        for z in ("tube", "annulus"):
            if c[f"{z}_diff_vs_first_m_per_s"] == "":
                row += ["reference", ""]
            else:
                row += [pm(fnum(c[f"{z}_diff_vs_first_m_per_s"]), fnum(c[f"{z}_diff_ci95_m_per_s"])),
                        verdict(c[f"{z}_diff_significant"] == "1", c[f"{z}_diff_correlated"] == "1")]
        rows.append(row)
    return md_table(header, rows)


def table_grid(study):
    """(ii) per grid member: the same as (i) without the differences."""
    keys = study["grid"]["keys"]
    header = [k.split(".")[-1] for k in keys]
    for z in ("tube", "annulus"):
        header += [f"{z} mean v_z ± 95 % (m/s)", f"{z} median", f"{z} share"]
    header.append("circulation (1/s)")
    rows = []
    for mem in study["grid"]["members"]:
        row = [mem["set"][k] for k in keys]
        for key in ZONES:
            z = mem["zones"][key]
            row += [pm(z["mean_vz"], z["mean_vz_ci95"]) + (" (corr.)" if z.get("mean_vz_correlated") else ""),
                    f"{z['median_vz']:+.3f}", f"{100 * z['share']:.1f} %"]
        row.append(f"{mem['circulation_per_s']:.1f}")
        rows.append(row)
    return md_table(header, rows)


def sensitivities(study):
    """Per (wall, coef, zone): the paired difference sens run - fixed run and the slope over the step."""
    fixed = study["models"]["fixed"]
    ts_fixed = read_table(fixed["dir"] / "timeseries.csv")
    warmup = fixed["summary"]["warmup_s"]
    res = {}
    for (wall, coef), s in study["sens"].items():
        ts = read_table(s["dir"] / "timeseries.csv")
        for zone in ZONES:
            d = paired_difference(ts_fixed, ts, zone, warmup)
            d["slope"], d["slope_ci95"] = d["mean"] / SENS_STEP, d["ci95"] / abs(SENS_STEP)
            d["from"], d["measured"] = fixed_applied(fixed["summary"], wall, coef)
            sw = s["summary"]["walls"][wall]
            # Without impacts in the sensitivity run the lowered value is only what was set.
            d["to"] = sw[f"mean_{coef}"] if sw["impacts"] else round(d["from"] + SENS_STEP, 6)
            res[(wall, coef, zone)] = d
    return res


def table_sens(sens):
    """(iii) the sensitivities: difference, slope, batches and verdict per wall.coef and zone."""
    header = ["wall.coef", "applied (fixed → run)", "zone", "Δ mean v_z ± 95 % (m/s)",
              "slope d v_z/d coef ± 95 % (m/s)", "batches", "significant"]
    rows = []
    for (wall, coef, zone), d in sens.items():
        note = "" if d["measured"] else " (scene; no impacts)"
        rows.append([f"{wall}.{coef}", f"{d['from']:.3f} → {d['to']:.3f}{note}", ZONE_LABEL[zone],
                     pm(d["mean"], d["ci95"]), pm(d["slope"], d["slope_ci95"]), d["batches"],
                     verdict(d["significant"], d["correlated"]) if d["valid"] else "n/a"])
    return md_table(header, rows)


def table_check(study):
    """This script's paired differences next to compare.csv's: an independent check of both."""
    fixed = study["models"]["fixed"]
    ts_fixed = read_table(fixed["dir"] / "timeseries.csv")
    warmup = fixed["summary"]["warmup_s"]
    rows = []
    for name, m in list(study["models"].items())[1:]:
        ts = read_table(m["dir"] / "timeseries.csv")
        for zone, z in (("draft_tube", "tube"), ("annulus", "annulus")):
            d = paired_difference(ts_fixed, ts, zone, warmup)
            c = m["compare"]
            rows.append([name, ZONE_LABEL[zone],
                         pm(fnum(c[f"{z}_diff_vs_first_m_per_s"]), fnum(c[f"{z}_diff_ci95_m_per_s"])),
                         pm(d["mean"], d["ci95"]), d["batches"]])
    return md_table(["model", "zone", "compare.csv Δ ± 95 %", "this script Δ ± 95 %", "batches"], rows)


# ---------------------------------------------------------------------------------------------
# Figures

def model_colors(names):
    """One colour per model, the same in every figure."""
    cmap = plt.get_cmap("tab10")
    return {n: cmap(k % 10) for k, n in enumerate(names)}


def save(fig, figdir, name):
    """Write a figure and close it (many figures in one process)."""
    path = figdir / name
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    print(f"  wrote {path}")


def outside_legend(fig, ax):
    """One legend right of the panels: lines of every model cross the panels' corners."""
    fig.tight_layout(rect=(0, 0, 0.86, 1))
    fig.legend(*ax.get_legend_handles_labels(), loc="center right", fontsize=9, title="wall model")


def vz_points(ax, xs, means, cis, medians, color, labels):
    """Means with 95 % error bars and the medians as open diamonds, on categorical x positions."""
    ax.errorbar(xs, means, yerr=cis, fmt="o", color=color, capsize=4, ms=6, label="mean ± 95 %")
    # Beside the mean, not on it: a median inside the error bar would hide it.
    ax.plot(np.asarray(xs) + 0.18, medians, "D", mfc="none", mec=color, ms=6, label="median")
    ax.set_xticks(xs)
    ax.set_xticklabels(labels, rotation=30, ha="right")
    ax.grid(axis="y", alpha=0.3)


def fig_models_vz(study, figdir):
    """Per model (left) and per grid member (right): tube (top) and annulus (bottom) v_z."""
    names = list(study["models"])
    members = study["grid"]["members"]
    keys = study["grid"]["keys"]
    mlabels = ["\n".join(f"{k.split('.')[-1]}={m['set'][k]}" for k in keys) for m in members]
    fig, axes = plt.subplots(2, 2, figsize=(13, 8.5), sharey="row",
                             gridspec_kw=dict(width_ratios=[len(names), len(members)]))
    for row, (zone, z) in enumerate((("draft_tube", "tube"), ("annulus", "annulus"))):
        c = [m["compare"] for m in study["models"].values()]
        vz_points(axes[row, 0], np.arange(len(names)), [fnum(r[f"{z}_mean_vz_m_per_s"]) for r in c],
                  [fnum(r[f"{z}_mean_vz_ci95_m_per_s"]) for r in c],
                  [fnum(r[f"{z}_median_vz_m_per_s"]) for r in c], "tab:blue", names)
        g = [m["zones"][zone] for m in members]
        vz_points(axes[row, 1], np.arange(len(members)), [x["mean_vz"] for x in g],
                  [x["mean_vz_ci95"] for x in g], [x["median_vz"] for x in g], "tab:green", mlabels)
        axes[row, 1].tick_params(axis="x", labelrotation=0)
        for lab in axes[row, 1].get_xticklabels():
            lab.set_ha("center")
        axes[row, 0].set_ylabel(f"{ZONE_LABEL[zone]} v$_z$ (m/s)")
        axes[row, 0].axhline(fnum(c[0][f"{z}_mean_vz_m_per_s"]), color="gray", ls="--", lw=0.8)
    axes[0, 0].set_title("wall models (compare; dashed: fixed)")
    axes[0, 1].set_title("fixed coefficients, grid over walls.default")
    axes[0, 0].legend(loc="best", fontsize=9)
    axes[0, 1].legend(loc="best", fontsize=9)
    fig.suptitle("Mean particle v$_z$ (95 % batch-means interval) and median, measured after the warm-up")
    fig.tight_layout()
    save(fig, figdir, "models_vz.png")


def grid_matrix(study, zone):
    """Means and intervals of one zone on the e_n (rows) x e_t (columns) grid."""
    members = study["grid"]["members"]
    en = sorted({float(m["set"]["walls.default.e_n"]) for m in members})
    et = sorted({float(m["set"]["walls.default.e_t"]) for m in members})
    mean = np.full((len(en), len(et)), np.nan)
    ci = np.full_like(mean, np.nan)
    for m in members:
        i, j = en.index(float(m["set"]["walls.default.e_n"])), et.index(float(m["set"]["walls.default.e_t"]))
        mean[i, j], ci[i, j] = m["zones"][zone]["mean_vz"], m["zones"][zone]["mean_vz_ci95"]
    return en, et, mean, ci


def fig_grid_vz(study, figdir):
    """Heat maps of the grid's tube and annulus means, each cell annotated with mean +- ci."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    for ax, zone in zip(axes, ZONES):
        en, et, mean, ci = grid_matrix(study, zone)
        im = ax.imshow(mean, origin="lower", cmap="viridis", aspect="auto")
        fig.colorbar(im, ax=ax, label=f"{ZONE_LABEL[zone]} mean v$_z$ (m/s)")
        lo, hi = np.nanmin(mean), np.nanmax(mean)
        for i in range(len(en)):
            for j in range(len(et)):
                # Dark text on the bright end of viridis, white on the dark end.
                dark = hi > lo and (mean[i, j] - lo) / (hi - lo) > 0.6
                ax.text(j, i, f"{mean[i, j]:+.3f}\n± {ci[i, j]:.3f}", ha="center", va="center",
                        fontsize=10, color="black" if dark else "white")
        ax.set_xticks(range(len(et)))
        ax.set_xticklabels([f"{v:g}" for v in et])
        ax.set_yticks(range(len(en)))
        ax.set_yticklabels([f"{v:g}" for v in en])
        ax.set_xlabel("e$_t$ (walls.default)")
        ax.set_ylabel("e$_n$ (walls.default)")
        ax.set_title(f"{ZONE_LABEL[zone]}: mean v$_z$ ± 95 % (m/s)")
    fig.suptitle("Fixed-coefficient grid (the distributor keeps its own coefficients)")
    fig.tight_layout()
    save(fig, figdir, "grid_vz.png")


def fig_profiles_height(study, figdir):
    """v_z over height in the tube and the annulus, one line per model (empty bins left out)."""
    colors = model_colors(study["models"])
    fig, axes = plt.subplots(1, 2, figsize=(12, 6), sharey=True)
    for name, m in study["models"].items():
        p = read_table(m["dir"] / "profile_height.csv")
        z = 1e3 * 0.5 * (p["z_lo_m"] + p["z_hi_m"])
        for ax, zone in zip(axes, ("tube", "annulus")):
            vz = np.where(p[f"{zone}_count"] > 0, p[f"{zone}_vz_mean_m_per_s"], np.nan)
            ax.plot(vz, z, "-", color=colors[name], label=name, lw=1.5)
    for ax, title in zip(axes, ("draft tube", "annulus")):
        ax.axvline(0, color="gray", lw=0.8)
        ax.set_xlabel("mean v$_z$ (m/s)")
        ax.set_title(title)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("height above the distributor z (mm)")
    fig.suptitle("Vertical velocity over the tube's height, per wall model")
    outside_legend(fig, axes[-1])
    save(fig, figdir, "profiles_height.png")


def tube_radii(scene):
    """The draft tube wall's inner and outer radius (m) from the scene file, or None.

    Best effort: the shading only helps to read the radial profiles."""
    try:
        g = scene_toml(scene)["geometry"]
        r = 0.5 * g["tube_inner_diameter"]
        return r, r + g["tube_wall_thickness"]
    except (StudyError, KeyError, TypeError):
        return None


def fig_profiles_radius(study, figdir):
    """Radial v_z profiles, one panel per height band, one line per model."""
    colors = model_colors(study["models"])
    profiles = {n: read_table(m["dir"] / "profile_radius.csv") for n, m in study["models"].items()}
    bands = np.unique(next(iter(profiles.values()))["band"]).astype(int)
    fig, axes = plt.subplots(1, len(bands), figsize=(5 * len(bands), 5.5), sharey=True, squeeze=False)
    radii = tube_radii(next(iter(study["models"].values()))["summary"]["scene"])
    for ax, band in zip(axes[0], bands):
        for name, p in profiles.items():
            k = p["band"] == band
            r = 1e3 * 0.5 * (p["r_lo_m"][k] + p["r_hi_m"][k])
            vz = np.where(p["count"][k] > 0, p["vz_mean_m_per_s"][k], np.nan)
            ax.plot(r, vz, "-", color=colors[name], label=name, lw=1.5)
            z_lo, z_hi = 1e3 * p["z_lo_m"][k][0], 1e3 * p["z_hi_m"][k][0]
        if radii:
            ax.axvspan(1e3 * radii[0], 1e3 * radii[1], color="gray", alpha=0.3, label="tube wall")
        ax.axhline(0, color="gray", lw=0.8)
        ax.set_title(f"z = {z_lo:.0f}–{z_hi:.0f} mm")
        ax.set_xlabel("radius r (mm)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("mean v$_z$ (m/s)")
    fig.suptitle("Radial profiles of v$_z$ per height band along the tube (tube left of the grey wall)")
    outside_legend(fig, axes[0][-1])
    save(fig, figdir, "profiles_radius.png")


def zone_histograms(summary, zone):
    """Impact-angle and normal-speed histograms of the impacts that happened in a zone (on any
    wall; zones.csv's columns, summary.json's zones), and their count."""
    z = summary["zones"][zone]
    if "angle_histogram" not in z:
        raise StudyError(f"summary.json has no impact histograms per zone (zone {zone}): rerun the study "
                         "with a spoutflow that writes them")
    return np.array(z["angle_histogram"], float), np.array(z["speed_histogram"], float), int(z["impacts"])


IMPACT_ZONES = (("draft_tube", "in the draft tube"), ("annulus", "in the annulus"),
                ("gap", "in the gap (below the tube: the distributor's impacts)"))


def fig_impacts(study, figdir):
    """Normalised impact-angle and normal-speed distributions of the impacts in each zone, per model."""
    colors = model_colors(study["models"])
    first = next(iter(study["models"].values()))["summary"]
    da, ds = first["impact_histograms"]["angle_bin_deg"], first["impact_histograms"]["speed_bin_m_per_s"]
    fig, axes = plt.subplots(len(IMPACT_ZONES), 2, figsize=(13, 4.2 * len(IMPACT_ZONES)))
    for row, (zone, title) in enumerate(IMPACT_ZONES):
        n_speed = 0
        for name, m in study["models"].items():
            ang, spd, n = zone_histograms(m["summary"], zone)
            n_speed = len(spd)
            if n == 0:
                continue
            axes[row, 0].stairs(ang / ang.sum(), da * np.arange(len(ang) + 1), color=colors[name], lw=1.5,
                                label=f"{name} ({n})")
            axes[row, 1].stairs(spd / spd.sum(), ds * np.arange(len(spd) + 1), color=colors[name], lw=1.5,
                                label=f"{name} ({n})")
        axes[row, 0].set_xlabel("impact angle from the wall (deg)")
        axes[row, 0].set_ylabel(f"fraction of impacts per {da:g}° bin")
        axes[row, 1].set_xlabel(f"normal impact speed (m/s); the last bin holds all ≥ {ds * (n_speed - 1):g} m/s")
        axes[row, 1].set_ylabel(f"fraction per {ds:g} m/s bin")
        for ax in axes[row]:
            ax.set_title(f"impacts {title}")
            ax.grid(alpha=0.3)
        axes[row, 1].legend(fontsize=8, title="model (impacts)", title_fontsize=8, loc="upper right")
    fig.suptitle("Impact distributions after the warm-up, per zone and wall model")
    fig.tight_layout()
    save(fig, figdir, "impacts.png")


def applied(summary, zone, coef):
    """Mean coefficient applied in a zone; NaN without impacts there (then it measures nothing)."""
    z = summary["zones"][zone]
    return z[f"mean_{coef}"] if z.get("impacts") else np.nan


def fig_restitution(study, figdir):
    """Mean e_n and e_t applied at impacts in the tube and the annulus, per model (bars)."""
    names = list(study["models"])
    x = np.arange(len(names))
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5), sharey=True)
    for ax, coef in zip(axes, ("e_n", "e_t")):
        for k, (zone, color) in enumerate(zip(ZONES, ("tab:red", "tab:blue"))):
            vals = [applied(m["summary"], zone, coef) for m in study["models"].values()]
            bars = ax.bar(x + (k - 0.5) * 0.38, vals, 0.38, color=color, label=ZONE_LABEL[zone])
            ax.bar_label(bars, fmt="%.2f", fontsize=8, padding=2)
        ax.set_xticks(x)
        ax.set_xticklabels(names, rotation=30, ha="right")
        ax.set_title(f"mean e$_{coef[-1]}$ applied at impacts in the zone")
        ax.set_ylim(0, 1.22)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("coefficient of restitution (-)")
    axes[0].legend(loc="upper center", ncol=2)
    fig.tight_layout()
    save(fig, figdir, "restitution_applied.png")


def fig_sensitivities(sens, figdir):
    """Slopes with 95 % intervals per wall.coef, tube and annulus; filled: significant."""
    labels = [f"{w}.{c}" for w in SENS_WALLS for c in SENS_COEFS]
    y = np.arange(len(labels))[::-1]
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.5), sharey=True)
    for ax, zone, color in zip(axes, ZONES, ("tab:red", "tab:blue")):
        for yk, (w, c) in zip(y, [(w, c) for w in SENS_WALLS for c in SENS_COEFS]):
            d = sens[(w, c, zone)]
            ax.errorbar(d["slope"], yk, xerr=d["slope_ci95"], fmt="o", color=color, capsize=4, ms=7,
                        mfc=color if d["significant"] else "white")
            if d["correlated"]:
                ax.annotate("corr.", (d["slope"], yk), textcoords="offset points", xytext=(6, 5), fontsize=8)
        ax.axvline(0, color="gray", lw=0.8)
        ax.set_yticks(y)
        ax.set_yticklabels(labels)
        ax.set_xlabel("d(mean v$_z$)/d(coefficient) (m/s per unit)")
        ax.set_title(f"{ZONE_LABEL[zone]} (filled: significant at 5 %)")
        ax.grid(alpha=0.3)
    fig.suptitle(f"One-at-a-time sensitivities: coefficient lowered by {-SENS_STEP:g} from the fixed run, "
                 "paired with it, ± 95 %")
    fig.tight_layout()
    save(fig, figdir, "sensitivities.png")


# ---------------------------------------------------------------------------------------------
# Report

def results_text(study, sens):
    """The Markdown results: the three tables of the study and the check of the differences."""
    fixed = study["models"]["fixed"]["summary"]
    head = (f"# Wall-model study\n\nScene `{fixed['scene']}`, {fixed['particles']} particles, "
            f"{fixed['simulated_time_s']:g} s simulated, measured after {fixed['warmup_s']:g} s, seed {fixed['seed']}. "
            "v_z in m/s; ± the 95 % batch-means interval; share: fraction of the particle-samples in the zone; "
            "(corr.): batch means still correlated, the interval is too narrow and the verdict not to be trusted.\n")
    parts = [head,
             "## (i) Wall models\n\nMeans, intervals, medians and the paired differences vs `fixed` from "
             "compare.csv; shares and circulation from each model's summary.json.\n", table_models(study),
             "\n## (ii) Fixed-coefficient grid (walls.default; the distributor keeps its own)\n", table_grid(study),
             "\n## (iii) Sensitivities\n\nΔ: the sensitivity run minus the fixed compare run, paired batch means "
             "over the timeseries.csv rows after the warm-up (this script); slope = Δ / "
             f"({SENS_STEP:g}).\n", table_sens(sens),
             "\n## Check: paired differences vs fixed, compare.csv and this script\n\nThe batches are the "
             "same, so the intervals agree; the means differ by design (compare: the ratio-of-sums mean over "
             "all the rows used; this script: the mean of the batch values, which weights the batches "
             "equally) and move apart when a zone's occupancy varies from batch to batch (few particles). "
             "Both halve the batches at the same lag-1 limit, 1.645/√b.\n",
             table_check(study)]
    return "\n".join(parts) + "\n"


def do_report(args):
    """Figures into FIGDIR and the Markdown tables into the results file and stdout."""
    out = Path(args.out).resolve()
    study = load_study(out)
    if "fixed" not in study["models"]:
        raise StudyError(f"{out}/models/compare.csv has no `fixed` model: the differences need it")
    figdir = Path(args.figures).resolve() if args.figures else out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    sens = sensitivities(study)
    print("figures:")
    fig_models_vz(study, figdir)
    fig_grid_vz(study, figdir)
    fig_profiles_height(study, figdir)
    fig_profiles_radius(study, figdir)
    fig_impacts(study, figdir)
    fig_restitution(study, figdir)
    fig_sensitivities(sens, figdir)
    text = results_text(study, sens)
    results = Path(args.results).resolve() if args.results else out / "results.md"
    results.write_text(text)
    print("\n" + text)
    print(f"written: {results} and the figures in {figdir}")


def parse_args(argv):
    """Subcommands run, report and all (all takes both option sets)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    def run_opts(q):
        q.add_argument("--cli", required=True, help="the spoutflow binary")
        q.add_argument("--scene", default=str(REPO / "scenes/wurster.toml"), help="scene file (default %(default)s)")
        q.add_argument("-n", type=int, default=20000, help="particles (default %(default)s)")
        q.add_argument("--time", type=float, default=8.0, help="simulated time, s (default %(default)s)")
        q.add_argument("--warmup", type=float, default=4.0, help="warm-up before sampling, s (default %(default)s)")
        q.add_argument("--threads", type=int, default=os.cpu_count(), help="host threads (default %(default)s)")
        q.add_argument("--force", action="store_true", help="run steps again even if their outputs exist")
    def report_opts(q, out=True):
        if out:
            q.add_argument("--out", required=True, help="the study's output folder")
        q.add_argument("--figures", help="folder for the PNG figures (default OUT/figures)")
        q.add_argument("--results", help="Markdown results file (default OUT/results.md)")
    r = sub.add_parser("run", help="run the grid, the models and the sensitivities")
    run_opts(r)
    r.add_argument("--out", required=True, help="output folder")
    report_opts(sub.add_parser("report", help="figures and tables from OUT"))
    a = sub.add_parser("all", help="run, then report")
    run_opts(a)
    a.add_argument("--out", required=True, help="output folder")
    report_opts(a, out=False)
    return p.parse_args(argv)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        if args.command in ("run", "all"):
            do_run(args)
        if args.command in ("report", "all"):
            do_report(args)
    except StudyError as e:
        print(f"run_study.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
