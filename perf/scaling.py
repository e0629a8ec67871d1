#!/usr/bin/python3
"""perf/scaling.py: runs on MPI ranks, measured on this machine and modelled for a cluster.

Measured (each run's summary.json; the flagship's frozen gas solved once and read by every run
through lattice.field_file, so the runs time the particles):
  strong   the flagship's particles on 1 process x 1 thread, 1 x 2 threads, 2 ranks x 1 thread
  weak     half of them on 1 rank x 1 thread, all on 2 ranks x 1 thread
  coupling the flagship's lattice advanced with the particles (transient, two-way) on 2 ranks,
           short, after a short spin-up of its own: the bytes and collectives per step the code counted
  spin-up  the flagship's lattice spin-up alone (a short one) on 1 x 1, 1 x 2 and 2 ranks x 1 (z slabs
           with a halo exchange): MLUPS and the bytes per lattice step the code counted
Modelled, from the measured 1-thread particle rate, the spin-up's MLUPS per thread and the counted bytes and
collectives per step, for a network of --bandwidth Gb/s and --latency us:
  t_step(R) = n_R / rate_1  +  t_gas / R  +  s 2 alpha  +  c (2 log2 R) alpha  +  2 (R-1)/R  b / beta
with n_R the particles per rank, t_gas the whole lattice's s substeps on one rank (transient and
two-way only: the lattice steps on z slabs, one per rank, with two halo messages per substep, at
most one rank per plane), c the collectives and b the bytes per rank per step (ring all-reduce:
the velocity gathered after each advance, the two-way deposit, the halos); efficiency =
t_step(1) / t_step(R) (weak, n_R fixed, a lattice per rank's particles) or t_1 / (R t_step(R))
(strong). The spin-up alone on R slabs (N cells), per lattice step:
  t_lb(R) = N / R / mlups_1  +  2 (alpha + h / beta)      (h: one face, 5 nx ny values)
Writes perf/SCALING.md (--write) or prints it.

  /usr/bin/python3 perf/scaling.py [--cli build/release/bin/spoutflow] [--particles 150000] [--time 0.25] [--write]
"""
import argparse
import datetime
import json
import math
import os
import platform
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FLAGSHIP = os.path.join(ROOT, "scenes", "wurster.toml")


def spoutflow(cli, ranks, threads, args, out):
    cmd = [cli, "run", FLAGSHIP, "-q", "--snapshots", "0", "--out", out] + args
    if ranks > 1:
        launcher = [shutil.which("mpiexec") or "mpiexec", "-n", str(ranks), "--oversubscribe"]
        cmd = launcher + (["--allow-run-as-root"] if os.geteuid() == 0 else []) + cmd
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OMP_PROC_BIND="false")
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stderr[-2000:]}")
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def measure(a):
    work = os.path.join(a.work, "scaling")
    os.makedirs(work, exist_ok=True)
    field = os.path.join(work, "field", "gas_field.h5")
    if not os.path.exists(field):
        print("[scaling] solving the flagship's gas once (spin-up, a few minutes)", file=sys.stderr)
        spoutflow(a.cli, 1, 2, ["-n", "10", "--steps", "2", "--warmup", "0"], os.path.join(work, "field"))
    with open(os.path.join(work, "field", "summary.json")) as f:
        spun = json.load(f)
    frozen = ["--set", f"lattice.field_file={field}", "--time", str(a.time), "--warmup", str(a.time / 2)]
    n = a.particles
    runs = {}
    for key, ranks, threads, count in (("1x1", 1, 1, n), ("1x2", 1, 2, n), ("2x1", 2, 1, n), ("weak1", 1, 1, n // 2)):
        print(f"[scaling] {key}: {count} particles, {ranks} rank(s) x {threads} thread(s)", file=sys.stderr)
        runs[key] = spoutflow(a.cli, ranks, threads, ["-n", str(count)] + frozen, os.path.join(work, key))
    runs["weak2"] = runs["2x1"]
    for coupling in ("transient", "two-way"):
        print(f"[scaling] {coupling}: 2 ranks x 1 thread, {a.coupled_time} s", file=sys.stderr)
        # a saved field is frozen only: a short spin-up of its own (the bytes and collectives are the point)
        short_gas = ["--set", "lattice.spinup_time=0.002", "--set", "lattice.average_time=0.001", "--set",
                     "lattice.average_tolerance=0"]
        runs[coupling] = spoutflow(a.cli, 2, 1, ["-n", str(n), "--set", f"lattice.coupling={coupling}", "--time",
                                                 str(a.coupled_time), "--warmup", str(a.coupled_time / 2)] + short_gas,
                                   os.path.join(work, coupling))
    spin = ["-n", "10", "--steps", "2", "--warmup", "0", "--set", f"lattice.spinup_time={a.spinup_time}", "--set",
            f"lattice.average_time={a.spinup_time / 4}", "--set", "lattice.average_tolerance=0"]
    for key, ranks, threads in (("spin1x1", 1, 1), ("spin1x2", 1, 2), ("spin2x1", 2, 1)):
        print(f"[scaling] {key}: the lattice's spin-up, {ranks} rank(s) x {threads} thread(s)", file=sys.stderr)
        runs[key] = spoutflow(a.cli, ranks, threads, spin, os.path.join(work, key))
    # the lattice's rate on one thread, measured
    runs["mlups_1thread"] = runs["spin1x1"]["lattice"]["spinup_mlups"]
    return runs


def model_step(rate1, n_rank, gas_s, coll, bytes_rank, R, alpha, beta, substeps=0):
    """Seconds per step on R ranks (the docstring's formula)."""
    t = n_rank / rate1 + gas_s / R
    if R > 1:
        t += substeps * 2 * alpha + coll * 2 * math.log2(R) * alpha + 2 * (R - 1) / R * bytes_rank / beta
    return t


def report(runs, a):
    alpha, beta = a.latency * 1e-6, a.bandwidth * 1e9 / 8
    r11, r12, r21 = runs["1x1"], runs["1x2"], runs["2x1"]
    rate1 = r11["particle_steps_per_s"]
    lat = r11["lattice"]
    cells = lat["cells"][0] * lat["cells"][1] * lat["cells"][2]
    mlups1 = runs["mlups_1thread"]
    gas_s = cells * lat["substeps_per_particle_step"] / (mlups1 * 1e6)
    out = []
    now = datetime.date.today().isoformat()
    out.append("# Scaling on MPI ranks: measured here, modelled for a cluster\n")
    out.append(f"Written by `perf/scaling.py` on {now}, {a.machine} "
               f"({os.cpu_count()} cores, {platform.machine()}), the flagship `scenes/wurster.toml` with {a.particles} particles over "
               f"{a.time} s (its frozen gas read from one spin-up), `--snapshots 0`. Rates are particle-steps/s "
               "of the whole run's time loop.\n")
    out.append("## Measured\n")
    out.append("| run | ranks x threads | particles | particle-steps/s | vs 1 x 1 | bytes sent per step | collectives per step "
               "| halo messages per step |")
    out.append("|---|---|---|---|---|---|---|---|")

    def row(name, r, rt):
        rk = r["ranks"]
        out.append(f"| {name} | {rt} | {r['particles']} | {r['particle_steps_per_s']:.3g} | "
                   f"{r['particle_steps_per_s'] / rate1:.2f} | {rk['bytes_sent_per_step']:.3g} | "
                   f"{rk['collectives_per_step']:.3g} | {rk.get('messages_per_step', 0):.3g} |")
    row("strong", r11, "1 x 1")
    row("strong", r12, "1 x 2")
    row("strong", r21, "2 x 1")
    row("weak", runs["weak1"], "1 x 1")
    row("weak", runs["weak2"], "2 x 1")
    for c in ("transient", "two-way"):
        row(c, runs[c], "2 x 1")
    weak_eff = runs["weak2"]["particle_steps_per_s"] / (2 * runs["weak1"]["particle_steps_per_s"])
    out.append(f"\nStrong scaling 1 -> 2 ranks: x{r21['particle_steps_per_s'] / rate1:.2f} "
               f"(1 process x 2 threads: x{r12['particle_steps_per_s'] / rate1:.2f}); weak-scaling efficiency 1 -> 2 "
               f"ranks: {100 * weak_eff:.0f} %. The frozen gas sends nothing per step: the statistics are summed once, "
               "after the last step (about 100 kB per rank, outside these counts); two-way coupling sums the lattice's "
               "force array every step.\n")
    out.append("\n### The lattice's spin-up on z slabs\n")
    out.append("| ranks x threads | MLUPS | vs 1 x 1 | cells per rank | bytes sent per lattice step (all ranks) |")
    out.append("|---|---|---|---|---|")
    m11 = runs["spin1x1"]["lattice"]["spinup_mlups"]
    for key, rt in (("spin1x1", "1 x 1"), ("spin1x2", "1 x 2"), ("spin2x1", "2 x 1")):
        r = runs[key]
        rk = r["ranks"]
        per = f"{rk['lattice_cells_min']} to {rk['lattice_cells_max']}" if "lattice_cells_max" in rk else "all"
        out.append(f"| {rt} | {r['lattice']['spinup_mlups']:.3g} | {r['lattice']['spinup_mlups'] / m11:.2f} | {per} | "
                   f"{rk.get('spinup_bytes_per_lattice_step', 0):.3g} |")
    out.append("")
    out.append("## Modelled\n")
    out.append(f"Network: {a.bandwidth:g} Gb/s, {a.latency:g} us per message; per-rank rate {rate1:.3g} particle-steps/s "
               f"(1 thread, measured), the lattice at {mlups1:g} MLUPS per thread ({cells} cells x "
               f"{lat['substeps_per_particle_step']} substeps: {1e3 * gas_s:.1f} ms per particle step on every rank, "
               "transient and two-way only).\n")
    out.append("| gas | case | particles per rank | 8 ranks | 64 ranks | 1024 ranks |")
    out.append("|---|---|---|---|---|---|")
    cases = []
    subs = lat["substeps_per_particle_step"]
    nz = lat["cells"][2]
    for gas, key in (("frozen", "2x1"), ("transient", "transient"), ("two-way", "two-way")):
        rk = runs[key]["ranks"]
        coll, b = rk["collectives_per_step"], rk["bytes_sent_per_step"] / 2   # per rank
        g, sb = (0.0, 0) if gas == "frozen" else (gas_s, subs)
        # weak: a flagship lattice per rank's 1e7 particles (the lattice grows R-fold, its gathered
        # velocity and deposit with it); strong: the flagship's lattice, at most one rank per plane
        weak = [model_step(rate1, 1e7, g, coll, b, 1, alpha, beta) /
                model_step(rate1, 1e7, g * R, coll, b * R, R, alpha, beta, sb) for R in (8, 64, 1024)]
        t1 = model_step(rate1, 1e9, g, 0, 0, 1, alpha, beta)
        strong = [t1 / (R * model_step(rate1, 1e9 / R, g, coll, b, R, alpha, beta, sb)) if R <= nz or g == 0
                  else float("nan") for R in (8, 64, 1024)]
        cases.append((gas, weak, strong))
        pct = lambda e: "- (fewer planes than ranks)" if math.isnan(e) else f"{100 * e:.1f} %"
        out.append(f"| {gas} | weak | 1e7 | " + " | ".join(pct(e) for e in weak) + " |")
        out.append(f"| {gas} | strong, 1e9 in all | 1e9 / R | " + " | ".join(pct(e) for e in strong) + " |")
    nx, ny, nz = lat["cells"]
    face = 5 * nx * ny * (4 if r11["precision"] == "float" else 8)
    out.append(f"\nThe spin-up on R z slabs ({nz} planes: at most {nz} ranks), strong, the {cells}-cell flagship "
               f"lattice and one 8x larger (dx halved, {2 * nz} planes), at {mlups1:g} MLUPS per rank, two faces of "
               f"{face / 1e3:.3g} kB (x4 when dx is halved) per lattice step:\n")
    out.append("| lattice | 2 ranks | 8 ranks | 64 ranks |")
    out.append("|---|---|---|---|")
    for name, n_cells, planes, h in (("flagship", cells, nz, face), ("dx / 2", 8 * cells, 2 * nz, 4 * face)):
        effs = []
        for R in (2, 8, 64):
            if R > planes:
                effs.append("-")
                continue
            t1 = n_cells / (mlups1 * 1e6)
            tR = n_cells / R / (mlups1 * 1e6) + 2 * (alpha + h / beta)
            effs.append(f"{100 * t1 / (R * tR):.1f} %")
        out.append(f"| {name} | " + " | ".join(effs) + " |")
    frozen_weak = cases[0][1][2]
    out.append(f"\nFrozen gas at 1024 ranks, weak: {100 * frozen_weak:.1f} % (target >= 90 %: "
               f"{'met' if frozen_weak >= 0.9 else 'not met'}). Two-way coupling's bottleneck: the lattice steps on "
               "z slabs (its compute divides by R), but the particles keep their ranks wherever they fly, so every "
               "rank needs the whole velocity field after each advance, and the ranks sum the whole force array "
               f"({runs['two-way']['ranks']['bytes_sent_per_step'] / 2:.3g} B per rank per step here): bytes per rank "
               "that grow with the whole lattice, not with a rank's share. They cap the weak scaling (a lattice "
               "growing with the ranks) and, with the halo latency of every substep, the strong scaling; particles "
               "migrating to the rank that owns their slab would make both a slab's worth.\n")
    out.append("Not modelled: snapshots (gathered to the first rank: n x 60 B each) and the load imbalance "
               "(blocks of ids differ by at most one particle; the particles' cost per step differs by zone, which "
               "the id blocks spread evenly).\n")
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cli", default=os.path.join(ROOT, "build", "release", "bin", "spoutflow"))
    ap.add_argument("--particles", type=int, default=150000)
    ap.add_argument("--time", type=float, default=0.25, help="simulated s of the frozen-gas runs")
    ap.add_argument("--coupled-time", type=float, default=0.02, help="simulated s of the transient and two-way runs")
    ap.add_argument("--spinup-time", type=float, default=0.02, help="simulated s of the spin-up-only runs")
    ap.add_argument("--bandwidth", type=float, default=100.0, help="network Gb/s")
    ap.add_argument("--latency", type=float, default=2.0, help="network us per message")
    ap.add_argument("--work", default="/tmp/spoutflow-scaling")
    ap.add_argument("--machine", default="this machine", help="the machine's name in the text (perf/RESULTS.md's)")
    ap.add_argument("--write", action="store_true", help="write perf/SCALING.md")
    a = ap.parse_args()
    text = report(measure(a), a)
    if a.write:
        with open(os.path.join(ROOT, "perf", "SCALING.md"), "w") as f:
            f.write(text)
    print(text)


if __name__ == "__main__":
    main()
