#!/usr/bin/env python3
"""perf/tradeoff.py: the speed/accuracy table of the flagship scene, one fidelity knob at a time.

Each variant is the flagship (scenes/wurster.toml) with one knob changed, run with the same seed
and compared with a reference run (double, exponential-midpoint, dt = 1e-4 s, trilinear gas,
analytic SDF). The lattice gas is solved once (by the reference) and every variant reads the
same frozen field (lattice.field_file), so the table measures the particle side. A second
reference run with another seed gives the statistical noise floor: a knob whose error is below
it cannot be told from the reference at this particle count.

Writes perf/TRADEOFF.md (table, noise floor, recommendation; the lattice-resolution section that
perf/lattice_resolution.py writes is kept) and perf/tradeoff.png (Pareto plot: wall-clock time
against error in the mean draft-tube velocity).

  python3 perf/tradeoff.py [--particles N] [--time T] [--warmup W] [--cli build/release/bin/spoutflow]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(cli, scene_text, out, args):
    with tempfile.NamedTemporaryFile("w", suffix=".toml", dir=os.path.join(ROOT, "scenes"), delete=False) as f:
        f.write(scene_text)
        path = f.name
    try:
        cmd = [cli, "run", path, "--particles", str(args.particles), "--time", str(args.time), "--warmup",
               str(args.warmup), "--out", out, "--quiet", "--snapshots", "0"]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode not in (0, 3):   # 3: particles lost to numerical failure, a result the table reports
            sys.exit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    finally:
        os.unlink(path)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def metrics(s):
    z = s["zones"]
    c = s.get("circulation", {})
    return {
        "rate": s["particle_steps_per_s"],
        "wall": s["wall_clock_s"],
        "tube": z["draft_tube"]["mean_vz_m_per_s"],
        "annulus": z["annulus"]["mean_vz_m_per_s"],
        "circ": c.get("circulation_rate_particles_per_s", float("nan")),
        "cycle": c.get("cycle_time", {}).get("mean_s", float("nan")),
        "inside": s["wall_violations"],
        "errors": s["fates"]["error"],
        "truncated": s["truncated_particle_steps"],
    }


def rel(a, b):
    if b != b or a != a or b == 0:
        return float("nan")
    return abs(a - b) / abs(b)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--particles", type=int, default=20000)
    ap.add_argument("--time", type=float, default=3.0)
    ap.add_argument("--warmup", type=float, default=0.75)
    ap.add_argument("--cli", default=os.path.join(ROOT, "build/release/bin/spoutflow"))
    ap.add_argument("--work", default=os.path.join(tempfile.gettempdir(), "spoutflow-tradeoff"))
    args = ap.parse_args()
    # The field's path goes into scene files, where a relative path is relative to the scene's folder.
    args.work = os.path.abspath(args.work)
    if not os.access(args.cli, os.X_OK):
        sys.exit(f"{args.cli}: not found; build first (tools/setup.sh)")
    os.makedirs(args.work, exist_ok=True)

    base = 'extends = "wurster.toml"\n'
    ref_knobs = '[run]\nintegrator = "exponential-midpoint"\ndt = 1.0e-4\nsample_interval = 1.0e-3\n'
    t0 = time.time()
    ref_out = os.path.join(args.work, "reference")
    ref = run(args.cli, base + ref_knobs, ref_out, args)
    field = os.path.join(ref_out, "gas_field.h5")
    frozen = f'[lattice]\nfield_file = "{field}"\n'
    noise = run(args.cli, base + ref_knobs.replace("[run]\n", "[run]\nseed = 7\n") + frozen,
                os.path.join(args.work, "reference-seed7"), args)

    variants = [
        ("default: double, exponential, dt 5e-4, trilinear, analytic SDF", ""),
        ("float", '[run]\nprecision = "float"\n'),
        ("explicit Euler", '[run]\nintegrator = "euler"\n'),
        ("exponential-midpoint", '[run]\nintegrator = "exponential-midpoint"\n'),
        ("dt = 2.5e-4 s", '[run]\ndt = 2.5e-4\n'),
        ("dt = 1e-3 s", '[run]\ndt = 1.0e-3\nsample_interval = 2.0e-3\n'),
        ("dt = 2e-3 s", '[run]\ndt = 2.0e-3\nsample_interval = 4.0e-3\n'),
        ("nearest-cell gas", '[lattice]\ninterpolation = "nearest"\n'),
        ("baked SDF, 1 mm", '[geometry]\nsdf = "baked"\nsdf_cell = 1.0e-3\n'),
        ("baked SDF, 0.5 mm", '[geometry]\nsdf = "baked"\nsdf_cell = 0.5e-3\n'),
    ]
    models = ["grant-tabakoff", "forder", "thornton-ning", "power-law", "hard-sphere", "sommerfeld-huber"]
    rows = []
    R = metrics(ref)
    N = metrics(noise)
    for name, knob in variants:
        # the frozen field goes into the variant's [lattice] table (one table of each name per file)
        if "[lattice]\n" in knob:
            text = base + knob.replace("[lattice]\n", "[lattice]\n" + f'field_file = "{field}"\n')
        else:
            text = base + knob + frozen
        m = metrics(run(args.cli, text, os.path.join(args.work, name.split(":")[0].replace(" ", "_")), args))
        rows.append((name, m))
    model_rows = []
    for model in models:
        text = base + f'[walls.default]\nmodel = "{model}"\n[walls.distributor]\nmodel = "{model}"\n' + frozen
        model_rows.append((model, metrics(run(args.cli, text, os.path.join(args.work, "model-" + model), args))))
    # forces beyond drag and gravity (physics, like the wall models: the change is the force's effect)
    hard_sphere = '[walls.default]\nmodel = "hard-sphere"\n[walls.distributor]\nmodel = "hard-sphere"\n'
    forces = [("Saffman-Mei shear lift", '[forces]\nlift = "saffman-mei"\n'),
              ("Magnus lift (Oesterle-Bui Dinh)", '[forces]\nmagnus = "oesterle-bui-dinh"\n'),
              ("Saffman-Mei + Magnus", '[forces]\nlift = "saffman-mei"\nmagnus = "oesterle-bui-dinh"\n'),
              ("Magnus, hard-sphere walls (vs the hard-sphere row)", '[forces]\nmagnus = "oesterle-bui-dinh"\n' + hard_sphere)]
    force_rows = [(name, metrics(run(args.cli, base + knob + frozen, os.path.join(args.work, f"force-{k}"), args)))
                  for k, (name, knob) in enumerate(forces)]
    wall = time.time() - t0

    def line(name, m):
        return (f"| {name} | {m['rate']:.3g} | {m['wall']:.1f} | {R['wall'] / m['wall']:.2f} | {m['tube']:+.3f} | {100 * rel(m['tube'], R['tube']):.1f} % "
                f"| {m['annulus']:+.3f} | {100 * rel(m['annulus'], R['annulus']):.1f} % | {m['circ']:.4g} | "
                f"{100 * rel(m['circ'], R['circ']):.1f} % | {m['cycle']:.3g} | {100 * rel(m['cycle'], R['cycle']):.1f} % | "
                f"{m['inside']} | {m['errors']} | {m['truncated']} |")

    head = ("| variant | particle-steps/s | wall s | speed vs ref | tube v_z (m/s) | err | annulus v_z | err | circulation (1/s) "
            "| err | mean cycle (s) | err | in walls | lost | truncated steps |\n|:--|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
    md = [
        "# spoutflow: the speed/accuracy trade of the flagship scene",
        "",
        f"Generated by `python3 perf/tradeoff.py --particles {args.particles} --time {args.time} --warmup {args.warmup}` "
        f"on {time.strftime('%Y-%m-%d')} ({os.uname().nodename}, {os.cpu_count()} vCPU; {wall / 60:.1f} min in all).",
        "Each variant is scenes/wurster.toml with one knob changed, same seed, the same frozen lattice field "
        "(solved once by the reference run). Errors are relative to the reference: double, exponential-midpoint, "
        "dt = 1e-4 s, trilinear gas, analytic SDF. The noise floor is the reference rerun with another seed.",
        "",
        head,
        line("**reference** (midpoint, dt 1e-4)", R),
        line("reference, seed 7 (**noise floor**)", N),
    ]
    md += [line(n, m) for n, m in rows]
    md += ["", "## Wall-impact models (physics, not fidelity: the change is the model's effect, not an error)", "", head]
    md += [line(n, m) for n, m in model_rows]
    md += ["", "## Forces (physics, not fidelity: the change is the force's effect, with its cost)", "",
           "The flagship's walls have fixed coefficients: with Magnus lift its particles spin only as the gas's "
           "vorticity spins them. The last row has friction walls that spin them at each impact; its effect is "
           "its difference from the hard-sphere row of the wall-model table, not from the reference.", "", head]
    md += [line(n, m) for n, m in force_rows]
    floor = max(rel(N["tube"], R["tube"]), 1e-9)
    ok = [(n, m) for n, m in rows if rel(m["tube"], R["tube"]) <= 2 * floor and m["inside"] == 0 and m["errors"] == 0]
    best = min(ok, key=lambda r: r[1]["wall"]) if ok else None
    md += ["", "## Recommendation", ""]
    if best:
        md.append(f"Cost is the wall-clock time for the same simulated time (particle-steps/s alone favours small dt: "
                  f"a shorter step is cheaper, but there are more of them). Fastest variant within twice the noise floor "
                  f"({100 * floor:.1f} %) of the reference in the mean tube velocity, with no particle in a wall and none "
                  f"lost: **{best[0]}** ({best[1]['wall']:.1f} s, {R['wall'] / best[1]['wall']:.2f}x faster than the "
                  f"reference).")
    md.append("")
    path = os.path.join(ROOT, "perf", "TRADEOFF.md")
    # The lattice-resolution section is perf/lattice_resolution.py's (hours of runs): kept as it is.
    begin, end = "<!-- lattice-resolution:", "<!-- /lattice-resolution -->"
    old = open(path).read() if os.path.exists(path) else ""
    if begin in old and end in old:
        md += [old[old.index(begin):old.index(end) + len(end)], ""]
    with open(path, "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no Pareto plot (apt-get install python3-matplotlib)")
        return
    fig, ax = plt.subplots(figsize=(7, 5))
    for n, m in rows:
        e = max(100 * rel(m["tube"], R["tube"]), 1e-3)
        ax.scatter(m["wall"], e, color="C0")
        ax.annotate(n.split(":")[0], (m["wall"], e), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.axhline(100 * floor, color="grey", ls="--", label="noise floor (seed)")
    ax.scatter(R["wall"], 1e-3, marker="*", s=120, color="C3", label="reference (error 0, drawn at 1e-3 %)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall-clock s for the same simulated time (lower is cheaper)")
    ax.set_ylabel("error in mean draft-tube v_z (%)")
    ax.set_title(f"flagship speed/accuracy, {args.particles} particles, {args.time} s")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(ROOT, "perf", "tradeoff.png"), dpi=120)


if __name__ == "__main__":
    main()
